// throw_dataset: the soft-ball throwing datasets of thesis 5.2.1 through the offline throw
// (robot::ThrowSimulator: TDMP plan, HP6 follower, release at peak tool speed, flight model).
#include "throw_common.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>

namespace fs = std::filesystem;
using namespace datethin;

namespace {

constexpr const char* kHelp =
    R"(throw_dataset: soft-ball throwing datasets (thesis 5.2.1), CSV columns r,alpha,beta,h,R

  throw_dataset --out DIR [--seed 1] [--sizes 8,27,64,125,216,343,512,729,1000] [--test-size 125]
                [--models ballistic,adapted] [--threads 0] [--typical common/motion/data/throw.csv]

Meta parameters are drawn uniformly: beta in [-45, 45] deg, h in [0.04, 0.14] m, R in [0.5, 0.7] m,
tau = 5 s. Each set has its own stream (seed derived from --seed and the set size; the test set
from --seed and 0); the same draws are thrown with every flight model. Every throw runs the
offline path (docs/throwing.md); the task parameters are the landing radius r (m) and angle
alpha (deg). Writes DIR/<model>_train_<N>.csv and DIR/<model>_test.csv. A throw that fails (the
planner or arm refuses it) stops the program with exit code 1 naming the tuple.
Columns and units are those `datethin-learn train --inputs r,alpha --outputs beta,h,R` expects.

  --threads N   worker threads (0: all cores); the files do not depend on it
Exit codes: 0 done, 1 a throw failed or a file could not be written, 2 bad command line.
)";

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> out;
  for (const auto& c : throwing::split(s)) {
    const int n = std::stoi(c);
    if (n <= 0) throw std::invalid_argument("sizes must be > 0");
    out.push_back(n);
  }
  return out;
}

struct Draw {
  double beta_deg, h_m, R_m;
};

// The set's own stream: std::mt19937_64 (its output is fixed by the standard) seeded with
// splitmix64(seed, set index); uniforms from the top 53 bits (not std:: distributions, which are
// implementation-defined).
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::vector<Draw> draw_set(std::uint64_t seed, std::uint64_t set_index, int n) {
  std::mt19937_64 rng(splitmix64(splitmix64(seed) ^ set_index));
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<Draw> d(static_cast<std::size_t>(n));
  for (auto& x : d) {
    x.beta_deg = -45.0 + 90.0 * uniform();
    x.h_m = 0.04 + 0.10 * uniform();
    x.R_m = 0.50 + 0.20 * uniform();
  }
  return d;
}

struct DatasetOptions {
  std::string out_dir;
  std::uint64_t seed = 1;
  std::vector<int> sizes{8, 27, 64, 125, 216, 343, 512, 729, 1000};
  int test_size = 125;
  std::vector<robot::FlightModel> models{robot::FlightModel::ballistic,
                                         robot::FlightModel::adapted};
  unsigned threads = 0;
  std::string typical = throwing::default_typical();
};

std::vector<robot::FlightModel> parse_models(const std::string& list) {
  std::vector<robot::FlightModel> models;
  for (const auto& m : throwing::split(list)) {
    const auto model = robot::flight_model_from_string(m);
    if (!model)
      throw std::invalid_argument("unknown flight model '" + m + "' (ballistic, adapted)");
    models.push_back(*model);
  }
  return models;
}

// False for --help (printed); throws std::invalid_argument on a bad command line.
bool parse_command_line(int argc, char** argv, DatasetOptions& o) {
  for (throwing::Args args(argc, argv, 1); args.next();) {
    const std::string& a = args.name();
    auto value = [&args] { return args.value(); };
    if (args.is_help()) {
      std::cout << kHelp;
      return false;
    } else if (a == "--out") {
      o.out_dir = value();
    } else if (a == "--seed") {
      o.seed = std::stoull(value());
    } else if (a == "--sizes") {
      o.sizes = parse_sizes(value());
    } else if (a == "--test-size") {
      o.test_size = std::stoi(value());
      if (o.test_size <= 0) throw std::invalid_argument("--test-size must be > 0");
    } else if (a == "--models") {
      o.models = parse_models(value());
    } else if (a == "--threads") {
      o.threads = static_cast<unsigned>(std::stoul(value()));
    } else if (a == "--typical") {
      o.typical = value();
    } else {
      throw std::invalid_argument("unknown option " + a);
    }
  }
  if (o.out_dir.empty()) throw std::invalid_argument("--out DIR is required");
  return true;
}

struct Set {
  std::string name;
  std::uint64_t index;
  int n;
};

std::vector<robot::ThrowOutcome> throw_all(const robot::ThrowSimulator& sim,
                                           const std::vector<Draw>& draws, robot::FlightModel model,
                                           unsigned threads, const std::string& file) {
  std::vector<robot::ThrowOutcome> results(draws.size());
  throwing::parallel_for(
      draws.size(), threads,
      [&](std::size_t i) {
        results[i] = sim.simulate({draws[i].beta_deg, draws[i].h_m, draws[i].R_m, 5.0}, model);
      },
      [&](std::size_t done) {
        if (done % 100 == 0 || done == draws.size()) {
          std::cerr << "\rthrow_dataset: " << file << " " << done << "/" << draws.size()
                    << std::flush;
        }
      });
  std::cerr << "\n";
  return results;
}

void write_csv(const std::string& file, const std::vector<Draw>& draws,
               const std::vector<robot::ThrowOutcome>& results) {
  std::ofstream csv(file);
  if (!csv) throw std::runtime_error(file + ": cannot write");
  csv << "r,alpha,beta,h,R\n";
  char line[200];
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const robot::ThrowOutcome& o = results[i];
    if (!o.ok) {
      throw std::runtime_error(file + ": tuple " + std::to_string(i) + " (beta " +
                               std::to_string(draws[i].beta_deg) + " deg, h " +
                               std::to_string(draws[i].h_m) + " m, R " +
                               std::to_string(draws[i].R_m) + " m) failed: " + o.reason);
    }
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g\n", o.landing.radius_m,
                  o.landing.angle_deg, draws[i].beta_deg, draws[i].h_m, draws[i].R_m);
    csv << line;
  }
  if (!csv) throw std::runtime_error(file + ": write failed");
}

void write_datasets(const DatasetOptions& o) {
  const robot::ThrowSimulator sim = throwing::make_simulator(o.typical);
  fs::create_directories(o.out_dir);
  std::vector<Set> sets;
  for (const int n : o.sizes)
    sets.push_back({"train_" + std::to_string(n), static_cast<std::uint64_t>(n), n});
  sets.push_back({"test", 0, o.test_size});
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t throws = 0;
  for (const Set& set : sets) {
    const std::vector<Draw> draws = draw_set(o.seed, set.index, set.n);
    for (const robot::FlightModel model : o.models) {
      const std::string file =
          (fs::path(o.out_dir) / (std::string(robot::to_string(model)) + "_" + set.name + ".csv"))
              .string();
      write_csv(file, draws, throw_all(sim, draws, model, o.threads, file));
      throws += draws.size();
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "throw_dataset: " << throws << " throws in " << s << " s ("
            << 1e3 * s / static_cast<double>(throws) << " ms per throw, wall)\n";
}

}  // namespace

int main(int argc, char** argv) {
  DatasetOptions o;
  try {
    if (!parse_command_line(argc, argv, o)) return 0;
  } catch (const std::exception& e) {
    std::cerr << "throw_dataset: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  try {
    write_datasets(o);
  } catch (const std::exception& e) {
    std::cerr << "throw_dataset: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
