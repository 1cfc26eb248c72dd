// SPDX-License-Identifier: MIT
// TOML mutation fuzz of `admix config check`: mutants of small valid configs of every job (a
// value replaced by a hostile one, a line deleted, doubled, swapped or cut, a key misspelt, a
// stray line, a table renamed), from a fixed seed so that every run tries the same mutants. Each
// is checked in a forked child with a time limit: no crash, no hang, exit code 0 or 2 only, and
// with 2 every error line located (file:line:col, a --set, or the file and a key).
#include "command_support.hpp"

#include "pipeline/commands/registry.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::vector<std::string>& bases() {
  static const std::vector<std::string> b = {
      "job = \"collide\"\nmode = \"impact\"\nspeed = \"0.1 m/s\"\ndt_fraction = 0.2\n[projectile]\nradius = \"2.5 um\"\n"
      "restitution = 0.5\n[sweep]\nv_min = \"1 mm/s\"\nv_max = \"1 m/s\"\n",
      "job = \"agglomerate\"\n[primary]\nradius = \"2.5 um\"\nwork_of_adhesion = \"0.02 J/m^2\"\n[agglomerate]\n"
      "placement = \"random_sphere\"\nn_primaries = 10\ninitial_packing_fraction = 0.1\npull_fraction = 0.01\nseed = 7\n"
      "target_packing_fraction = 0.0\n[output]\nfile = \"a.h5\"\n",
      "job = \"impact\"\n[agglomerate]\nn_primaries = 10\n[carrier]\nradius = \"50 um\"\nname = \"sphere\"\n[impact]\n"
      "speeds = [\"0.5 m/s\", \"2 m/s\"]\nn_directions = 2\ndirection = [1.0, 0.0, 0.0]\nseed = 3\ngap = \"1 um\"\n"
      "max_steps = 1000\n[snapshots]\ninterval = 0\n",
      "job = \"dispersion\"\n[carrier]\nradius = \"20 um\"\n[drug]\nradius = \"1.5 um\"\n[dispersion]\nn_drug = 20\n"
      "speeds = [2.0, 4.0]\nshell_thickness = \"3 um\"\ncrush_fraction = 0.3\n[wall]\nwork_of_adhesion = 0.0\n",
      "job = \"pbm\"\n[output]\ntimes = [1.0, 2.0]\n[population]\nn_carriers = 1e12\n[population.carriers.lactose]\n"
      "first_layer_capacity = -1.0\nfraction = 1.0\n[population.clusters]\nsizes = [20]\nper_carrier = [2.0]\n[rates]\n"
      "impact = 1.0\n[[kernels.groups]]\nn_primaries = 20\ncapture_family = \"zero_one_inflated_beta\"\ncapture_p1 = 1.0\n"
      "[check]\nquantities = [\"mean_load\"]\nexpected = [25.0]\n",
      "job = \"carriers\"\nseed = 3\n[generation]\nequivalent_diameter = \"40 um\"\nn_max = 8\n[carriers.round]\n"
      "shape = \"sphere\"\n[carriers.long]\nd2 = 0.1\n[carriers.wavy]\nmodes = [2, 3]\nvalues = [0.1, 0.05]\n",
      "job = \"mix\"\n[mixer]\nkind = \"couette\"\nsettle_time = \"1 ms\"\nmix_time = \"2 ms\"\nsample_interval = \"1 ms\"\n"
      "[couette]\ninner_radius = \"0.3 mm\"\nouter_radius = \"0.55 mm\"\n[carrier]\ncount = 10\nradius = \"50 um\"\n[load]\n"
      "agglomerates = 2\n[agglomerate]\nn_primaries = 10\n",
      "job = \"fit\"\nname = \"k\"\nseed = 2\nconfidence = 0.9\nfamilies = [\"beta\"]\n[bootstrap]\nreplicates = 9\n",
      "job = \"pipeline\"\n[pipeline]\ndirectory = \"p\"\n[agglomerate]\nconfig = \"" ADMIX_SOURCE_DIR
      "/configs/impact/agglomerate.toml\"\nset = [\"agglomerate.n_primaries=20\"]\n[impact]\nconfig = \"" ADMIX_SOURCE_DIR
      "/configs/quickstart.toml\"\n",
  };
  return b;
}

const std::vector<std::string> kValues = {
    "-1", "0", "1e308", "-1e308", "nan", "inf", "-inf", "4294967316", "9223372036854775807", "1e12", "1000000000000",
    "\"\"", "\"abc\"", "\"5 kg\"", "\"1 um\"", "\"-3 m/s\"", "\"1e400 m\"", "[]", "[1, 2, 3]", "[0.0, 0.0, 0.0]",
    "[2.0, 1.0]", "[\"a\", 1]", "true", "{a = 1}", "2026-01-01", "[[1], [2]]", "\"/nonexistent/x.h5\"",
    "\"" ADMIX_SOURCE_DIR "/configs/quickstart.toml\"", "0.5", "2", "1e-30", "\"400 rpm\"", "\"all\"",
};
const std::vector<std::string> kLines = {
    "[", "x = ", "= 3", "[[agglomerate]]", "job = 7", "a.b.c = 1", "\"unterminated", "[impact]", "[carrier.x.y]",
    "speeds = [", "n_primaries = 1e12", "file = \"/nonexistent.h5\"", "[dispersion]\nunits_from = \"/none.h5\"",
    "[agglomerate]\nfile = \"/none.h5\"", "[carrier]\nset = \"/none.toml\"", "dt = \"1 s\"", "\x01\x02", "# comment",
    "[kernels]\nfile = \"/none.h5\"", "job = \"impact\"",
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// One mutant of `text`; `rng` is a std::mt19937_64, whose sequence is fixed by the standard
// (distributions are not, so indices are taken modulo).
std::string mutate(const std::string& text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  std::vector<std::string> lines = lines_of(text);
  if (lines.empty()) return kLines[pick(kLines.size())] + "\n";
  const std::size_t op = pick(9);
  const std::size_t at = pick(lines.size());
  switch (op) {
    case 0:
    case 1: {  // a value replaced (the most telling mutation: twice as often)
      const auto eq = lines[at].find('=');
      if (eq != std::string::npos) lines[at] = lines[at].substr(0, eq + 1) + " " + kValues[pick(kValues.size())];
      else lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), "x = " + kValues[pick(kValues.size())]);
      break;
    }
    case 2: lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(at)); break;
    case 3: {
      const std::string twice = lines[at];
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), twice);
      break;
    }
    case 4: {  // a key misspelt
      const auto eq = lines[at].find('=');
      if (eq != std::string::npos && eq > 1) lines[at][pick(eq - 1)] = static_cast<char>('a' + pick(26));
      break;
    }
    case 5: lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), kLines[pick(kLines.size())]); break;
    case 6: return text.substr(0, pick(text.size()));  // cut anywhere
    case 7: std::swap(lines[at], lines[pick(lines.size())]); break;
    default: {  // a table renamed or a header turned into an array of tables
      for (std::size_t k = 0; k < lines.size(); ++k) {
        auto& l = lines[(at + k) % lines.size()];
        if (l.empty() || l[0] != '[') continue;
        l = pick(2) ? "[" + l + "]" : "[carrier_x" + l.substr(1);
        break;
      }
    }
  }
  // Two mutations in a quarter of the mutants.
  std::string out = joined(lines);
  if (pick(4) == 0) return mutate(out, rng);
  return out;
}

struct Outcome {
  bool exited = false;
  int code = -1;
  int signal = 0;
  bool hung = false;
  std::string err;
};

// `admix config check FILE` in a forked child, with a time limit.
Outcome check_in_child(const fs::path& file, const fs::path& err_file) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(fd, 2);
    ::dup2(null, 1);
    std::string a0 = "admix", a1 = "config", a2 = "check", a3 = file.string();
    char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
    const int code = admix::pipeline::run_cli(4, argv);
    std::fflush(nullptr);
    ::_exit(code);
  }
  Outcome o;
  int status = 0;
  const auto start = std::chrono::steady_clock::now();
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(30)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      o.hung = true;
      return o;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  o.exited = WIFEXITED(status);
  o.code = o.exited ? WEXITSTATUS(status) : -1;
  o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  std::ifstream in(err_file);
  std::ostringstream s;
  s << in.rdbuf();
  o.err = s.str();
  return o;
}

TEST(ConfigFuzz, MutantsNeverCrashHangOrGoUnlocated) {
  constexpr int kPerBase = 40;  // 9 bases: 360 mutants
  const fs::path dir = admix::pipeline::test_support::scratch_file("config_fuzz", "");
  std::mt19937_64 rng(20261221);
  static const std::regex located(R"(^error: (--set |[^:\s][^:]*:[1-9][0-9]*:[0-9]+: |[^:\s][^:]*: key '))");
  int mutants = 0, valid = 0, invalid = 0;
  for (std::size_t b = 0; b < bases().size(); ++b) {
    // The bases themselves are valid.
    const fs::path base = dir / ("base_" + std::to_string(b) + ".toml");
    std::ofstream(base) << bases()[b];
    const Outcome ok = check_in_child(base, dir / "base.err");
    EXPECT_TRUE(ok.exited && ok.code == 0) << "base " << b << ":\n" << bases()[b] << ok.err;
    for (int k = 0; k < kPerBase; ++k) {
      const std::string text = mutate(bases()[b], rng);
      const fs::path file = dir / ("mutant_" + std::to_string(mutants) + ".toml");
      std::ofstream(file, std::ios::binary) << text;
      const Outcome o = check_in_child(file, dir / "mutant.err");
      ++mutants;
      const std::string shown = "mutant " + std::to_string(mutants - 1) + " of base " + std::to_string(b) + ":\n" + text;
      ASSERT_FALSE(o.hung) << "hung: " << shown;
      ASSERT_TRUE(o.exited) << "killed by signal " << o.signal << ": " << shown << o.err;
      ASSERT_TRUE(o.code == 0 || o.code == 2) << "exit code " << o.code << ": " << shown << o.err;
      if (o.code == 0) {
        ++valid;
        continue;
      }
      ++invalid;
      std::istringstream lines(o.err);
      int errors = 0;
      for (std::string line; std::getline(lines, line);) {
        if (line.rfind("error:", 0) != 0) continue;
        ++errors;
        EXPECT_TRUE(std::regex_search(line, located)) << "not located: " << line << "\n" << shown;
      }
      EXPECT_GT(errors, 0) << shown << o.err;
      fs::remove(file);
    }
  }
  EXPECT_GE(mutants, 300);
  // The mutants reach both outcomes (a fuzz whose mutants all fail, or all pass, tests little).
  EXPECT_GT(valid, 10);
  EXPECT_GT(invalid, 150);
  std::printf("config fuzz: %d mutants, %d valid, %d refused\n", mutants, valid, invalid);
}

}  // namespace
