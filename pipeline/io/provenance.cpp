// SPDX-License-Identifier: MIT
#include "pipeline/io/provenance.hpp"

#include <hdf5.h>
#include <sundials/sundials_config.h>
#include <Eigen/Core>
#include <boost/version.hpp>
#include <fmt/format.h>
#include <gsl/gsl_version.h>

#include <chrono>
#include <ctime>

namespace admix::pipeline::io {

std::string git_commit() { return ADMIX_GIT_COMMIT; }

std::string library_versions() {
  return fmt::format("admix {} (commit {}), HDF5 {}.{}.{}, SUNDIALS {}, Eigen {}.{}.{}, Boost {}.{}.{}, GSL {}, fmt {}, "
                     "compiler {}",
                     ADMIX_VERSION, git_commit(), H5_VERS_MAJOR, H5_VERS_MINOR, H5_VERS_RELEASE, SUNDIALS_VERSION,
                     EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, BOOST_VERSION / 100000,
                     BOOST_VERSION / 100 % 1000, BOOST_VERSION % 100, GSL_VERSION, FMT_VERSION, __VERSION__);
}

void write_provenance(H5Writer& w, const config::Config* cfg, const CommonOptions& opts, const RunInfo& info) {
  w.group("/h5md");
  w.attribute("/h5md", "version", std::vector<std::int64_t>{1, 1});
  w.group("/h5md/author");
  w.attribute("/h5md/author", "name", std::string("admix user"));
  w.group("/h5md/creator");
  w.attribute("/h5md/creator", "name", std::string("admix"));
  w.attribute("/h5md/creator", "version", std::string(ADMIX_VERSION));

  if (cfg) {
    w.write("/parameters/config_verbatim", cfg->source_text());
    w.write("/parameters/config_resolved", cfg->resolved_toml());
    w.attribute("/parameters", "config_file", cfg->source_path());
    w.attribute("/parameters", "job", cfg->job());
    if (!cfg->overrides().empty()) w.write("/parameters/overrides", cfg->overrides());
  }
  std::string cmd;
  for (const auto& a : opts.argv) cmd += (cmd.empty() ? "" : " ") + a;
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  w.group("/parameters/provenance");
  w.attribute("/parameters/provenance", "command_line", cmd);
  w.attribute("/parameters/provenance", "git_commit", git_commit());
  w.attribute("/parameters/provenance", "library_versions", library_versions());
  w.attribute("/parameters/provenance", "finished_utc", std::string(stamp));
  w.attribute("/parameters/provenance", "wall_time_s", info.wall_s);
  w.attribute("/parameters/provenance", "threads", static_cast<std::int64_t>(info.threads));
  std::vector<std::int64_t> seeds(info.seeds.begin(), info.seeds.end());
  if (!seeds.empty()) w.write("/parameters/provenance/seeds", seeds);
}

}  // namespace admix::pipeline::io
