// throw_movement: the throwing experiment's evaluation (issue 7 items 4-5): baseline mappings, and
// the meta-parameter and movement errors of a mapping's predictions on the test set (thesis 5.5,
// fig. 14).
#include "throw_common.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <iostream>

using namespace datethin;

namespace {

constexpr const char* kHelp =
    R"(throw_movement: baselines and movement error for the soft-ball throwing experiment

  throw_movement baseline --kind geometric|linear --train TRAIN.csv --test TEST.csv --out PRED.csv
      geometric: beta = alpha, R = r, h = the training mean of h (the identity-like guess);
      linear:    least squares (beta, h, R) = A [1, r, alpha] on the training set.
      Writes r,alpha,beta,h,R per test row (the columns `datethin-learn predict` writes, in_domain aside).

  throw_movement score --model ballistic|adapted --test TEST.csv --predictions PRED.csv [--threads 0] [--header]
      Meta-parameter errors of the predictions against the test set's (MAE beta in deg, MSAE h and
      MSAE R as fractions), then each predicted (beta, h, R) is thrown through the offline path with
      the flight model, and its landing is compared with the requested (r, alpha) of the test row:
      movement MSAE r (fraction) and MAE alpha (deg). Prints one CSV row (--header: the header first):
      mae_beta_deg,msae_h,msae_R,movement_msae_r,movement_mae_alpha_deg,failed_throws,n
      A predicted throw the planner or the arm refuses counts in failed_throws and not in the means.

  throw_movement profile --beta DEG --h M --R M [--model ballistic|adapted] --out PROFILE.csv
      One throw from the thesis start: per control period t_s, planned and executed tool speed, tool
      position; a last comment line gives the release time, speed and the landing (docs/throwing.md plot).

Exit codes: 0 done, 1 a file is missing or malformed, 2 bad command line.
)";

struct Options {
  std::string command, kind, train, test, out, predictions, model = "ballistic";
  double beta = 0.0, h = 0.09, R = 0.6;
  unsigned threads = 0;
  bool header = false;
};

struct Columns {
  std::vector<double> r, alpha, beta, h, R;
};

Columns columns(const std::string& path) {
  const throwing::Table t = throwing::read_table(path);
  Columns c;
  const std::size_t ir = t.column("r", path), ia = t.column("alpha", path),
                    ib = t.column("beta", path), ih = t.column("h", path),
                    i_radius = t.column("R", path);
  for (const auto& row : t.rows) {
    c.r.push_back(row[ir]);
    c.alpha.push_back(row[ia]);
    c.beta.push_back(row[ib]);
    c.h.push_back(row[ih]);
    c.R.push_back(row[i_radius]);
  }
  if (c.r.empty()) throw std::runtime_error(path + ": no rows");
  return c;
}

int baseline(const Options& o) {
  const Columns train = columns(o.train);
  const Columns test = columns(o.test);
  const auto n = static_cast<Eigen::Index>(test.r.size());
  Eigen::MatrixXd pred(n, 3);
  if (o.kind == "geometric") {
    double h_mean = 0.0;
    for (const double h : train.h) h_mean += h;
    h_mean /= static_cast<double>(train.h.size());
    for (Eigen::Index i = 0; i < n; ++i) pred.row(i) << test.alpha[i], h_mean, test.r[i];
  } else if (o.kind == "linear") {
    const auto m = static_cast<Eigen::Index>(train.r.size());
    Eigen::MatrixXd X(m, 3), Y(m, 3);
    for (Eigen::Index i = 0; i < m; ++i) {
      X.row(i) << 1.0, train.r[i], train.alpha[i];
      Y.row(i) << train.beta[i], train.h[i], train.R[i];
    }
    const Eigen::MatrixXd A = X.colPivHouseholderQr().solve(Y);
    for (Eigen::Index i = 0; i < n; ++i)
      pred.row(i) = Eigen::RowVector3d(1.0, test.r[i], test.alpha[i]) * A;
  } else {
    std::cerr << "throw_movement: --kind must be geometric or linear\n";
    return 2;
  }
  std::ofstream csv(o.out);
  if (!csv) throw std::runtime_error(o.out + ": cannot write");
  csv << "r,alpha,beta,h,R\n";
  char line[200];
  for (Eigen::Index i = 0; i < n; ++i) {
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g\n", test.r[i], test.alpha[i],
                  pred(i, 0), pred(i, 1), pred(i, 2));
    csv << line;
  }
  if (!csv) throw std::runtime_error(o.out + ": write failed");
  return 0;
}

int score(const Options& o) {
  const auto model = robot::flight_model_from_string(o.model);
  if (!model) {
    std::cerr << "throw_movement: --model must be ballistic or adapted\n";
    return 2;
  }
  const Columns test = columns(o.test);
  const Columns pred = columns(o.predictions);
  if (pred.r.size() != test.r.size()) {
    throw std::runtime_error(o.predictions + ": " + std::to_string(pred.r.size()) + " rows, " +
                             o.test + " has " + std::to_string(test.r.size()));
  }
  const std::size_t n = test.r.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(pred.r[i] - test.r[i]) > 1e-5 * std::max(1.0, std::abs(test.r[i])) ||
        std::abs(pred.alpha[i] - test.alpha[i]) > 1e-4) {
      throw std::runtime_error(o.predictions + ": row " + std::to_string(i + 1) +
                               " is not the test set's (r, alpha)");
    }
  }
  double mae_beta = 0, msae_h = 0, msae_R = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mae_beta += std::abs(pred.beta[i] - test.beta[i]);
    msae_h += std::abs(pred.h[i] - test.h[i]) / std::abs(test.h[i]);
    msae_R += std::abs(pred.R[i] - test.R[i]) / std::abs(test.R[i]);
  }
  const double dn = static_cast<double>(n);
  const robot::ThrowSimulator sim = throwing::make_simulator(throwing::default_typical());
  std::vector<robot::ThrowOutcome> thrown(n);
  throwing::parallel_for(
      n, o.threads,
      [&](std::size_t i) {
        thrown[i] = sim.simulate({pred.beta[i], pred.h[i], pred.R[i], 5.0}, *model);
      },
      [](std::size_t) {});
  double msae_r = 0, mae_alpha = 0;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!thrown[i].ok) {
      ++failed;
      std::cerr << "throw_movement: row " << i + 1 << " not thrown: " << thrown[i].reason << "\n";
      continue;
    }
    msae_r += std::abs(thrown[i].landing.radius_m - test.r[i]) / std::abs(test.r[i]);
    mae_alpha += std::abs(thrown[i].landing.angle_deg - test.alpha[i]);
  }
  const double thrown_n = static_cast<double>(n - failed);
  if (o.header)
    std::cout
        << "mae_beta_deg,msae_h,msae_R,movement_msae_r,movement_mae_alpha_deg,failed_throws,n\n";
  std::printf("%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%zu\n", mae_beta / dn, msae_h / dn, msae_R / dn,
              thrown_n > 0 ? msae_r / thrown_n : std::nan(""),
              thrown_n > 0 ? mae_alpha / thrown_n : std::nan(""), failed, n);
  return 0;
}

int profile(const Options& o) {
  const auto model = robot::flight_model_from_string(o.model);
  if (!model) {
    std::cerr << "throw_movement: --model must be ballistic or adapted\n";
    return 2;
  }
  const robot::ThrowSimulator sim = throwing::make_simulator(throwing::default_typical());
  std::vector<robot::ThrowTracePoint> trace;
  const robot::ThrowOutcome t =
      sim.simulate_from({o.beta, o.h, o.R, 5.0}, *model, sim.typical_start_joints(), &trace);
  if (!t.ok) throw std::runtime_error("throw failed: " + t.reason);
  std::ofstream csv(o.out);
  if (!csv) throw std::runtime_error(o.out + ": cannot write");
  csv << "t_s,planned_speed_mps,executed_speed_mps,x_m,y_m,z_m\n";
  char line[200];
  for (const auto& p : trace) {
    std::snprintf(line, sizeof line, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f\n", p.time_s,
                  p.planned_speed_mps, p.tool_velocity_mps.norm(), p.tool_m.x(), p.tool_m.y(),
                  p.tool_m.z());
    csv << line;
  }
  std::snprintf(line, sizeof line,
                "# release t_s %.3f speed_mps %.4f at (%.4f, %.4f, %.4f) velocity (%.4f, %.4f, "
                "%.4f); landing r %.4f m alpha %.3f deg after %.3f s\n",
                t.release_time_s, t.peak_speed_mps, t.release.position_m.x(),
                t.release.position_m.y(), t.release.position_m.z(), t.release.velocity_mps.x(),
                t.release.velocity_mps.y(), t.release.velocity_mps.z(), t.landing.radius_m,
                t.landing.angle_deg, t.landing.flight_time_s);
  csv << line;
  std::cout << line;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    if (argc < 2) throw std::invalid_argument("a command is required (baseline, score, profile)");
    o.command = argv[1];
    if (o.command == "--help" || o.command == "-h") {
      std::cout << kHelp;
      return 0;
    }
    if (o.command != "baseline" && o.command != "score" && o.command != "profile")
      throw std::invalid_argument("unknown command " + o.command);
    for (throwing::Args args(argc, argv, 2); args.next();) {
      const std::string& a = args.name();
      auto value = [&args] { return args.value(); };
      if (args.is_help()) {
        std::cout << kHelp;
        return 0;
      } else if (a == "--kind")
        o.kind = value();
      else if (a == "--train")
        o.train = value();
      else if (a == "--test")
        o.test = value();
      else if (a == "--out")
        o.out = value();
      else if (a == "--predictions")
        o.predictions = value();
      else if (a == "--model")
        o.model = value();
      else if (a == "--threads")
        o.threads = static_cast<unsigned>(std::stoul(value()));
      else if (a == "--header")
        o.header = true;
      else if (a == "--beta")
        o.beta = std::stod(value());
      else if (a == "--h")
        o.h = std::stod(value());
      else if (a == "--R")
        o.R = std::stod(value());
      else
        throw std::invalid_argument("unknown option " + a);
    }
    if (o.command == "profile" && o.out.empty()) throw std::invalid_argument("profile needs --out");
    if (o.command != "profile" && o.test.empty()) throw std::invalid_argument("--test is required");
    if (o.command == "baseline" && (o.train.empty() || o.out.empty() || o.kind.empty())) {
      throw std::invalid_argument("baseline needs --kind, --train and --out");
    }
    if (o.command == "score" && o.predictions.empty())
      throw std::invalid_argument("score needs --predictions");
  } catch (const std::exception& e) {
    std::cerr << "throw_movement: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  try {
    if (o.command == "profile") return profile(o);
    return o.command == "baseline" ? baseline(o) : score(o);
  } catch (const std::exception& e) {
    std::cerr << "throw_movement: " << e.what() << "\n";
    return 1;
  }
}
