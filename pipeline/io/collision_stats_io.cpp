// SPDX-License-Identifier: MIT
// HDF5 layout of the mixer's collision statistics (see collision_stats_io.hpp).
#include "pipeline/io/collision_stats_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace admix::pipeline::io {

namespace {

void check_histogram(const std::vector<double>& edges, const std::vector<double>& p, const std::string& what,
                     std::vector<std::string>& problems) {
  if (edges.empty() && p.empty()) return;
  if (edges.size() != p.size() + 1) {
    problems.push_back(fmt::format("{}: {} edges for {} bins (need one more edge than bins)", what, edges.size(), p.size()));
    return;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(edges[i + 1] > edges[i])) problems.push_back(fmt::format("{}: bin edges do not ascend at bin {}", what, i));
    if (!(p[i] >= 0.0)) problems.push_back(fmt::format("{}: probability {} of bin {} is negative", what, p[i], i));
    sum += p[i];
  }
  // All zero: a histogram of no events (a pair class the run never saw).
  if (!p.empty() && sum != 0.0 && std::abs(sum - 1.0) > 1e-9) problems.push_back(fmt::format("{}: probabilities sum to {:.12g}, not 1", what, sum));
}

}  // namespace

void write_collision_stats(H5Writer& w, const records::CollisionStats& s, const std::string& group) {
  const std::string g = group;
  std::vector<std::string> problems;
  check_histogram(s.speed_bin_edges_m_s, s.speed_probability, "f(V)", problems);
  if (!s.cluster_size_edges.empty() && s.cluster_size_edges.size() != s.cluster_carrier_rate_per_s.size() + 1)
    problems.push_back("cluster-carrier rates: need one more size edge than rates");
  if (!s.free_clusters_per_carrier.empty() && s.free_clusters_per_carrier.size() != s.cluster_carrier_rate_per_s.size())
    problems.push_back("free clusters per carrier: one value per size bin");
  for (const auto& h : s.speed_by_class) {
    if (h.pair_class.empty() || h.pair_class.find('/') != std::string::npos || h.pair_class == "." || h.pair_class == "..")
      problems.push_back(fmt::format("pair class '{}' cannot name an HDF5 group", h.pair_class));
    if (h.bin_edges_m_s.size() != h.probability.size() + 1 && !(h.bin_edges_m_s.empty() && h.probability.empty()))
      problems.push_back(fmt::format("pair class '{}': need one more edge than bins", h.pair_class));
    if (!h.contact_probability.empty() && h.contact_probability.size() != h.probability.size())
      problems.push_back(fmt::format("pair class '{}': the contact begins' f(V) has other bins", h.pair_class));
  }
  if (!problems.empty()) {
    std::string m;
    for (const auto& p : problems) m += (m.empty() ? "" : "; ") + p;
    throw std::invalid_argument(fmt::format("collision statistics for {}: {}", w.final_path().string(), m));
  }
  w.group(g);
  w.attribute(g, "layout_version", static_cast<std::int64_t>(kCollisionStatsLayoutVersion));
  w.attribute(g, "mode", s.mode);
  w.attribute(g, "n_carriers", static_cast<std::int64_t>(s.n_carriers));
  w.attribute(g, "duration_s", s.duration_s);
  w.attribute(g, "carrier_carrier_rate_per_s", s.carrier_carrier_rate_per_s);
  w.attribute(g, "carrier_wall_rate_per_s", s.carrier_wall_rate_per_s);
  w.attribute(g, "agglomerate_carrier_rate_per_s", s.agglomerate_carrier_rate_per_s);
  w.attribute(g, "carrier_carrier_contact_rate_per_s", s.carrier_carrier_contact_rate_per_s);
  w.attribute(g, "carrier_wall_contact_rate_per_s", s.carrier_wall_contact_rate_per_s);
  w.attribute(g, "agglomerate_carrier_contact_rate_per_s", s.agglomerate_carrier_contact_rate_per_s);
  w.attribute(g, "collision_gap_fraction", s.collision_gap_fraction);
  w.write(g + "/speed_bin_edges_m_s", s.speed_bin_edges_m_s);
  w.write(g + "/speed_probability", s.speed_probability);
  w.attribute(g + "/speed_probability", "unit", std::string("1"));
  w.write(g + "/cluster_size_edges", std::vector<std::int64_t>(s.cluster_size_edges.begin(), s.cluster_size_edges.end()));
  w.attribute(g + "/cluster_size_edges", "unit", std::string("1"));
  w.write(g + "/cluster_carrier_rate_per_s", s.cluster_carrier_rate_per_s);
  if (!s.cluster_carrier_contact_rate_per_s.empty())
    w.write(g + "/cluster_carrier_contact_rate_per_s", s.cluster_carrier_contact_rate_per_s);
  if (!s.free_clusters_per_carrier.empty()) {
    w.write(g + "/free_clusters_per_carrier", s.free_clusters_per_carrier);
    w.attribute(g + "/free_clusters_per_carrier", "unit", std::string("1"));
  }
  std::vector<std::string> classes;
  for (const auto& h : s.speed_by_class) classes.push_back(h.pair_class);
  w.write(g + "/pair_classes", classes);
  w.attribute(g + "/pair_classes", "unit", std::string("1"));
  w.group(g + "/by_class");
  for (const auto& h : s.speed_by_class) {
    const std::string c = g + "/by_class/" + h.pair_class;
    w.group(c);
    w.attribute(c, "n_events", static_cast<std::int64_t>(h.n_events));
    w.attribute(c, "mean_m_s", h.mean_m_s);
    w.write(c + "/bin_edges_m_s", h.bin_edges_m_s);
    w.write(c + "/probability", h.probability);
    w.attribute(c + "/probability", "unit", std::string("1"));
    if (!h.contact_probability.empty()) {  // the contact begins, where they were counted
      w.attribute(c, "n_contact_begins", static_cast<std::int64_t>(h.n_contact_begins));
      w.write(c + "/contact_probability", h.contact_probability);
      w.attribute(c + "/contact_probability", "unit", std::string("1"));
    }
  }
}

records::CollisionStats read_collision_stats(const H5Reader& r, const std::string& group) {
  const std::string file = r.path().string();
  const std::string g = group;
  if (!r.exists(g))
    throw std::invalid_argument(fmt::format("{}: no collision statistics (group {} is missing; a mixer result has it)", file, g));
  if (!r.has_attribute(g, "layout_version") || r.attribute_int(g, "layout_version") != kCollisionStatsLayoutVersion)
    throw std::invalid_argument(fmt::format("{}: {}: collision statistics layout version {}; this build reads version {}", file, g,
                                            r.has_attribute(g, "layout_version") ? r.attribute_int(g, "layout_version") : 0,
                                            kCollisionStatsLayoutVersion));
  std::vector<std::string> problems;
  records::CollisionStats s;
  auto attr_d = [&](const char* name, double& out) {
    if (r.has_attribute(g, name)) out = r.attribute_double(g, name);
    else problems.push_back(fmt::format("attribute {} is missing", name));
  };
  auto reals = [&](const std::string& path) {
    if (r.exists(path)) return r.read_doubles(path);
    problems.push_back(fmt::format("dataset {} is missing", path));
    return std::vector<double>{};
  };
  if (r.has_attribute(g, "n_carriers")) s.n_carriers = static_cast<int>(r.attribute_int(g, "n_carriers"));
  else problems.push_back("attribute n_carriers is missing");
  if (r.has_attribute(g, "mode")) s.mode = r.attribute_string(g, "mode");
  attr_d("duration_s", s.duration_s);
  attr_d("carrier_carrier_rate_per_s", s.carrier_carrier_rate_per_s);
  attr_d("carrier_wall_rate_per_s", s.carrier_wall_rate_per_s);
  attr_d("agglomerate_carrier_rate_per_s", s.agglomerate_carrier_rate_per_s);
  // Results written before collisions were told from contact begins counted every begin: their
  // contact rates are their rates.
  const bool has_contacts = r.has_attribute(g, "carrier_wall_contact_rate_per_s");
  auto contact = [&](const char* name, double rate) { return has_contacts ? r.attribute_double(g, name) : rate; };
  s.carrier_carrier_contact_rate_per_s = contact("carrier_carrier_contact_rate_per_s", s.carrier_carrier_rate_per_s);
  s.carrier_wall_contact_rate_per_s = contact("carrier_wall_contact_rate_per_s", s.carrier_wall_rate_per_s);
  s.agglomerate_carrier_contact_rate_per_s =
      contact("agglomerate_carrier_contact_rate_per_s", s.agglomerate_carrier_rate_per_s);
  s.collision_gap_fraction = has_contacts ? contact("collision_gap_fraction", 0.0) : 0.0;
  for (const auto& [name, v] : {std::pair<const char*, double>{"carrier_carrier_rate_per_s", s.carrier_carrier_rate_per_s},
                                {"carrier_wall_rate_per_s", s.carrier_wall_rate_per_s},
                                {"agglomerate_carrier_rate_per_s", s.agglomerate_carrier_rate_per_s},
                                {"duration_s", s.duration_s}})
    if (!(v >= 0.0) || !std::isfinite(v)) problems.push_back(fmt::format("{} = {} is not a finite non-negative number", name, v));
  if (s.n_carriers < 0) problems.push_back(fmt::format("n_carriers = {} is negative", s.n_carriers));
  if (s.mode != "full" && s.mode != "carrier-only")
    problems.push_back(fmt::format("mode '{}' is neither \"full\" nor \"carrier-only\"", s.mode));
  s.speed_bin_edges_m_s = reals(g + "/speed_bin_edges_m_s");
  s.speed_probability = reals(g + "/speed_probability");
  check_histogram(s.speed_bin_edges_m_s, s.speed_probability, "f(V) (speed_bin_edges_m_s, speed_probability)", problems);
  if (r.exists(g + "/cluster_size_edges"))
    for (auto e : r.read_ints(g + "/cluster_size_edges")) s.cluster_size_edges.push_back(static_cast<int>(e));
  else
    problems.push_back(fmt::format("dataset {}/cluster_size_edges is missing", g));
  s.cluster_carrier_rate_per_s = reals(g + "/cluster_carrier_rate_per_s");
  s.cluster_carrier_contact_rate_per_s = r.exists(g + "/cluster_carrier_contact_rate_per_s")
                                             ? r.read_doubles(g + "/cluster_carrier_contact_rate_per_s")
                                             : s.cluster_carrier_rate_per_s;
  if (s.cluster_carrier_contact_rate_per_s.size() != s.cluster_carrier_rate_per_s.size())
    problems.push_back(fmt::format("cluster_carrier_contact_rate_per_s has {} entries for {} size bins",
                                   s.cluster_carrier_contact_rate_per_s.size(), s.cluster_carrier_rate_per_s.size()));
  if (r.exists(g + "/free_clusters_per_carrier")) {  // absent in older results
    s.free_clusters_per_carrier = reals(g + "/free_clusters_per_carrier");
    if (s.free_clusters_per_carrier.size() != s.cluster_carrier_rate_per_s.size())
      problems.push_back(fmt::format("free_clusters_per_carrier has {} entries for {} size bins",
                                     s.free_clusters_per_carrier.size(), s.cluster_carrier_rate_per_s.size()));
    for (double v : s.free_clusters_per_carrier)
      if (!(v >= 0.0) || !std::isfinite(v))
        problems.push_back(fmt::format("free_clusters_per_carrier has {} (not a finite non-negative number)", v));
  }
  if (!s.cluster_size_edges.empty() || !s.cluster_carrier_rate_per_s.empty()) {
    if (s.cluster_size_edges.size() != s.cluster_carrier_rate_per_s.size() + 1)
      problems.push_back(fmt::format("cluster_size_edges has {} entries for {} rates (need one more)", s.cluster_size_edges.size(),
                                     s.cluster_carrier_rate_per_s.size()));
    for (std::size_t i = 1; i < s.cluster_size_edges.size(); ++i)
      if (!(s.cluster_size_edges[i] > s.cluster_size_edges[i - 1])) problems.push_back("cluster_size_edges do not ascend");
    for (double v : s.cluster_carrier_rate_per_s)
      if (!(v >= 0.0)) problems.push_back(fmt::format("cluster_carrier_rate_per_s has a negative rate {}", v));
  }
  const std::vector<std::string> classes =
      r.exists(g + "/pair_classes") ? r.read_strings(g + "/pair_classes") : std::vector<std::string>{};
  for (const auto& name : classes) {
    const std::string c = g + "/by_class/" + name;
    if (!r.exists(c)) {
      problems.push_back(fmt::format("pair class '{}' is listed but {} is missing", name, c));
      continue;
    }
    records::SpeedHistogram h;
    h.pair_class = name;
    h.n_events = r.has_attribute(c, "n_events") ? r.attribute_int(c, "n_events") : 0;
    h.mean_m_s = r.has_attribute(c, "mean_m_s") ? r.attribute_double(c, "mean_m_s") : 0.0;
    h.bin_edges_m_s = reals(c + "/bin_edges_m_s");
    h.probability = reals(c + "/probability");
    check_histogram(h.bin_edges_m_s, h.probability, "pair class '" + name + "'", problems);
    h.n_contact_begins = r.has_attribute(c, "n_contact_begins") ? r.attribute_int(c, "n_contact_begins") : h.n_events;
    h.contact_probability = r.exists(c + "/contact_probability") ? r.read_doubles(c + "/contact_probability") : h.probability;
    check_histogram(h.bin_edges_m_s, h.contact_probability, "pair class '" + name + "' contact begins", problems);
    s.speed_by_class.push_back(std::move(h));
  }
  if (!problems.empty()) {
    std::string m;
    for (const auto& p : problems) m += "\n  " + p;
    throw std::invalid_argument(fmt::format("{}: {}: bad collision statistics:{}", file, g, m));
  }
  return s;
}

records::CollisionStats read_collision_stats(const std::filesystem::path& file, const std::string& group) {
  if (!std::filesystem::exists(file))
    throw std::invalid_argument(fmt::format("{}: no such collision statistics file", file.string()));
  const H5Reader r(file);
  return read_collision_stats(r, group);
}

}  // namespace admix::pipeline::io
