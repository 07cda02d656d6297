#include "report_page.hpp"

#include "datethin/bunch/camera.hpp"
#include "datethin/vision/draw.hpp"
#include "datethin/vision/perception.hpp"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <sys/wait.h>
#include <unistd.h>

namespace datethin::report {
namespace {

cv::Point pixel(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Runs `program script` in `dir`; returns its exit code (127 when it cannot be started).
int run_in(const std::filesystem::path& dir, const std::string& program,
           const std::string& script) {
  const pid_t pid = ::fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    ::execlp(program.c_str(), program.c_str(), script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Up to `n` tasks worth drawing as paths: re-planned ones first, then the first DONE ones.
std::vector<std::uint64_t> path_examples(const RunData& run, std::size_t n) {
  std::vector<std::uint64_t> replanned, plain;
  for (const auto& [id, paths] : run.planned) {
    const auto g = run.geometry.find(id);
    if (g == run.geometry.end() || !g->second.cut_position_m || !run.executed.contains(id))
      continue;
    (paths.size() > 1 ? replanned : plain).push_back(id);
  }
  std::vector<std::uint64_t> out;
  for (const auto* list : {&replanned, &plain}) {
    for (const auto id : *list) {
      if (out.size() < n) out.push_back(id);
    }
  }
  return out;
}

}  // namespace

std::optional<Eigen::Vector2d> project(const ExampleFrame& frame,
                                       const Eigen::Vector3d& point_base_m) {
  bunch::PinholeCamera camera;
  camera.width_px = frame.bgr.cols;
  camera.height_px = frame.bgr.rows;
  camera.fx_px = frame.intrinsics.fx_px;
  camera.fy_px = frame.intrinsics.fy_px;
  camera.cx_px = frame.intrinsics.cx_px;
  camera.cy_px = frame.intrinsics.cy_px;
  camera.base_T_camera = frame.base_T_camera;
  return camera.project(point_base_m);
}

std::vector<Figure> draw_frames(const RunData& run, const std::filesystem::path& dir) {
  std::vector<Figure> figures;
  auto frames = run.frames;
  std::sort(frames.begin(), frames.end(), [](const auto& a, const auto& b) {
    return std::pair{a.whorl, a.epoch} < std::pair{b.whorl, b.epoch};
  });
  const auto& truths = run.book.truths();
  for (const auto& f : frames) {
    vision::PerceptionInput in;
    in.bgr = f.bgr;
    in.grey = f.grey;
    in.intrinsics = f.intrinsics;
    in.base_T_camera = f.base_T_camera;
    if (const auto s = run.sonar.find({f.bunch_id, f.frame_sequence}); s != run.sonar.end()) {
      in.range = vision::RangeMeasurement{.range_m = s->second.range_m,
                                          .sensor_position_base_m = s->second.sensor_position_m};
    }
    const vision::PerceptionResult result = vision::perceive(in);
    cv::Mat image = vision::draw_result(f.bgr, result);
    const int thick = std::max(1, image.cols / 640);
    const auto g = run.geometry.find(f.bunch_id);
    std::string caption =
        fmt::format("bunch {} (whorl {}, epoch {})", f.bunch_id, f.whorl, f.epoch);
    if (g != run.geometry.end()) {
      if (g->second.bundling_point_m) {
        if (const auto p = project(f, *g->second.bundling_point_m)) {
          cv::circle(image, pixel(*p), 7 * thick, cv::Scalar(255, 0, 0), thick, cv::LINE_AA);
        }
      }
      if (g->second.goal_m) {
        if (const auto p = project(f, *g->second.goal_m)) {
          cv::drawMarker(image, pixel(*p), cv::Scalar(0, 255, 255), cv::MARKER_TILTED_CROSS,
                         14 * thick, 2 * thick, cv::LINE_AA);
        }
      }
      if (g->second.cut_position_m) {
        if (const auto p = project(f, *g->second.cut_position_m)) {
          cv::circle(image, pixel(*p), 5 * thick, cv::Scalar(0, 0, 255), 2 * thick, cv::LINE_AA);
        }
      }
    }
    for (const auto& o : run.book.outcomes()) {
      if (o.task_id != f.bunch_id) continue;
      if (o.done && o.fruits_left >= 0) {
        caption += fmt::format(
            ": L true {:.1f} cm, planned {:.1f} cm, cut at {:.1f} cm; fruits left {} (target {})",
            o.true_remaining_length_cm, o.planned_remaining_length_cm,
            o.achieved_remaining_length_cm, o.fruits_left, o.fruits_target);
      } else if (!o.done) {
        caption += fmt::format(": {} at {}: {}", o.status, o.stage, o.reason);
      }
      break;
    }
    if (const auto t = truths.find(f.bunch_id);
        t != truths.end() && caption.find("L true") == std::string::npos) {
      caption += fmt::format(" (true L {:.1f} cm)", t->second.remaining_length_cm);
    }
    const std::string file = fmt::format("frame_w{}_e{}_bunch{}.png", f.whorl, f.epoch, f.bunch_id);
    if (!cv::imwrite((dir / file).string(), image))
      throw std::runtime_error("cannot write " + (dir / file).string());
    figures.push_back({file, caption});
  }
  return figures;
}

std::vector<double> moving_target_errors_mm(const RunData& run) {
  std::vector<double> out;
  const auto& truths = run.book.truths();
  for (const auto& [bunch_id, sway] : run.sway) {
    const auto g = run.geometry.find(bunch_id);
    const auto t = truths.find(bunch_id);
    const std::optional<std::int64_t> when = cut_source_ns(run, bunch_id);
    if (g == run.geometry.end() || !g->second.cut_position_m || t == truths.end() || !when)
      continue;
    const Eigen::Vector3d rest_goal =
        sway.bundling_point_m + t->second.remaining_length_cm * 0.01 * sway.hanging_direction;
    out.push_back((*g->second.cut_position_m - sway.at(rest_goal, *when)).norm() * 1e3);
  }
  return out;
}

namespace {

// The gnuplot script being written, the figures it will draw and the folder of its data files.
struct PlotScript {
  std::filesystem::path data;
  std::string script;
  std::vector<Figure> figures;

  void histogram(const std::string& name, const std::vector<double>& values,
                 const std::string& xlabel, const std::string& title, const std::string& caption) {
    if (values.empty()) return;
    std::string text;
    for (const double v : values) text += fmt::format("{}\n", v);
    write_file(data / (name + ".dat"), text);
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    const double width = std::max((*hi - *lo) / 25.0, 1e-6);
    script += fmt::format(
        "set output '../{0}.png'\nset title '{1}'\nset xlabel '{2}'\nset ylabel 'tasks'\nunset "
        "logscale\n"
        "plot '{0}.dat' using (bin($1, {3})):(1.0) smooth frequency with boxes lc rgb '#4477aa' "
        "notitle\n",
        name, title, xlabel, width);
    figures.push_back({name + ".png", caption});
  }
};

void add_error_histograms(const RunData& run, const ChainSummary& summary, PlotScript& plots) {
  std::vector<double> length_error, movement;
  for (const auto& st : summary.scored) {
    length_error.push_back(st.achieved_cm - st.true_cm);
    movement.push_back(st.movement_error_mm);
  }
  plots.histogram("length_error", length_error, "achieved - true remaining length L [cm]",
                  fmt::format("Remaining length error over {} cuts", length_error.size()),
                  "Length error: the remaining length the arm's cut achieved minus BunchTruth's L "
                  "(full chain: perception, "
                  "learned mapping, planning, arm).");
  plots.histogram("movement_error", movement, "|tool at the cut - goal| [mm]",
                  fmt::format("Movement error over {} tasks", movement.size()),
                  "Movement error: distance from the arm's tool at the cut (thinning; the final "
                  "tool position for a throw) to the planned goal.");
  const auto moving = moving_target_errors_mm(run);
  plots.histogram("moving_target_error", moving, "|cut position - moving true goal| [mm]",
                  fmt::format("Cut error against the swaying target, {} bunches", moving.size()),
                  "Swaying bunches: distance from the final cut position to the true goal moved "
                  "by the sway at the moment "
                  "of the cut.");
}

// Latency per stage: p50 and p99, log scale (the arm stage is seconds, the others milliseconds).
void add_latency_plot(const ChainSummary& summary, PlotScript& plots) {
  std::string text;
  int rows = 0;
  for (const auto& row : summary.latency) {
    if (row.ms.count == 0) continue;
    const auto colon = row.name.find(':');
    text += fmt::format("\"{}\" {} {}\n", row.name.substr(0, colon), std::max(row.ms.p50, 1e-3),
                        std::max(row.ms.p99, 1e-3));
    ++rows;
  }
  if (rows == 0) return;
  write_file(plots.data / "latency.dat", text);
  plots.script +=
      "set output '../latency.png'\nset title 'Latency per stage (wall clock)'\nset xlabel ''\n"
      "set ylabel 'ms'\nset logscale y\nset style data histograms\nset style histogram "
      "clustered gap 1\n"
      "set xtics rotate by -20\n"
      "plot 'latency.dat' using 2:xtic(1) title 'p50' lc rgb '#4477aa', '' using 3 title 'p99' "
      "lc rgb '#ee6677'\n"
      "unset logscale\nset xtics norotate\nset style data points\n";
  plots.figures.push_back(
      {"latency.png",
       "Latency per stage from the samples' header wall-clock stamps, matched by task id and "
       "revision: p50 and p99. The arm stage includes the queue and the motion (on the "
       "simulated "
       "clock, faster than real time)."});
}

std::string points_text(const std::vector<Eigen::Vector3d>& points_m) {
  std::string text;
  for (const auto& p : points_m) text += fmt::format("{} {} {}\n", p.x(), p.y(), p.z());
  return text;
}

// Writes each revision's planned path of task `id`; returns the splot clauses that draw them.
std::string planned_path_clauses(std::uint64_t id, const std::vector<PlannedPath>& paths,
                                 PlotScript& plots) {
  std::string plot;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::string file = fmt::format("path_{}_planned_r{}.dat", id, paths[i].revision);
    write_file(plots.data / file, points_text(paths[i].points_m));
    // A legend entry for the first and the last plan; the re-plans between are thin lines.
    const bool named = i == 0 || i + 1 == paths.size();
    plot +=
        named
            ? fmt::format("'{}' using 1:2:3 with lines lw 2 title 'planned, revision {}{}', ", file,
                          paths[i].revision, paths[i].replanned ? " (re-planned, last)" : "")
            : fmt::format("'{}' using 1:2:3 with lines lw 0.5 lc rgb '#999999' notitle, ", file);
  }
  return plot;
}

// Planned paths (every revision) against the executed tool path.
void add_path_plot(const RunData& run, std::uint64_t id, PlotScript& plots) {
  const auto& paths = run.planned.at(id);
  std::string plot = "splot " + planned_path_clauses(id, paths, plots);
  write_file(plots.data / fmt::format("path_{}_executed.dat", id),
             points_text(run.executed.at(id)));
  plot += fmt::format(
      "'path_{}_executed.dat' using 1:2:3 with lines lw 1 dt 2 lc rgb 'black' title 'executed "
      "(ArmState)'",
      id);
  const auto& g = run.geometry.at(id);
  if (g.goal_m) {
    write_file(plots.data / fmt::format("path_{}_goal.dat", id),
               fmt::format("{} {} {}\n", g.goal_m->x(), g.goal_m->y(), g.goal_m->z()));
    plot += fmt::format(
        ", 'path_{}_goal.dat' using 1:2:3 with points pt 7 ps 2 lc rgb 'red' title 'goal'", id);
  }
  plots.script += fmt::format(
      "set output '../path_task{0}.png'\nset title 'Task {0}: planned and executed tool path "
      "(base frame)'\n"
      "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]'\nset view 60, 30\nset "
      "ticslevel 0\n{1}\n",
      id, plot);
  plots.figures.push_back(
      {fmt::format("path_task{}.png", id),
       fmt::format(
           "Task {}: the planner's Tight DMP path{} and the tool path the arm executed.", id,
           paths.size() > 1
               ? fmt::format(" ({} revisions: re-planned as the estimate moved)", paths.size())
               : std::string())});
}

}  // namespace

std::vector<Figure> plot_figures(const RunData& run, const ChainSummary& summary,
                                 const std::filesystem::path& dir, const std::string& gnuplot) {
  PlotScript plots{dir / "plots", {}, {}};
  std::filesystem::create_directories(plots.data);
  plots.script =
      "set terminal pngcairo size 900,600 enhanced font 'sans,11'\n"
      "set grid\n"
      "set style fill solid 0.6 border -1\n"
      "bin(x, w) = w * floor(x / w) + w / 2.0\n";
  add_error_histograms(run, summary, plots);
  add_latency_plot(summary, plots);
  for (const auto id : path_examples(run, 3)) add_path_plot(run, id, plots);

  write_file(plots.data / "plots.gp", plots.script);
  if (const int rc = run_in(plots.data, gnuplot, "plots.gp"); rc != 0) {
    throw std::runtime_error(
        fmt::format("{} plots.gp in {} failed (exit code {}); is gnuplot installed "
                    "(deploy/install-deps.sh)?",
                    gnuplot, plots.data.string(), rc));
  }
  return plots.figures;
}

namespace {

std::string page_head(const ChainSummary& summary, const std::string& recording_path,
                      const std::string& summary_text,
                      const std::vector<double>& moving_errors_mm) {
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>datethin main job "
      "report</title>\n"
      "<style>body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}pre{background:#"
      "f4f4f4;"
      "padding:1em;overflow-x:auto}figure{display:inline-block;vertical-align:top;margin:0.5em;max-"
      "width:560px}"
      "figure img{max-width:100%;border:1px solid "
      "#ccc}table{border-collapse:collapse}td,th{border:1px solid #ccc;"
      "padding:2px "
      "8px;text-align:right}td:first-child,th:first-child{text-align:left}</style></head><body>\n"
      "<h1>Date thinning: main job report</h1>\n";
  html += fmt::format(
      "<p>Recording: <code>{}</code>. {} bunches, {} completed, {} not completed, {} without an "
      "outcome, "
      "{} with more than one outcome.</p>\n",
      html_escape(recording_path), summary.bunches, summary.completed, summary.not_completed,
      summary.missing, summary.duplicates);
  html += "<h2>Summary</h2>\n<pre>" + html_escape(summary_text) + "</pre>\n";
  if (!moving_errors_mm.empty()) {
    const auto d = distribution(moving_errors_mm);
    html += fmt::format(
        "<p>Swaying bunches: final cut error against the moving target p50 {:.1f} mm, p99 {:.1f} "
        "mm "
        "over {} bunches.</p>\n",
        d.p50, d.p99, d.count);
  }
  return html;
}

std::string latency_table(const ChainSummary& summary) {
  std::string html =
      "<h2>Latency per stage (wall clock, "
      "ms)</h2>\n<table><tr><th>stage</th><th>n</th><th>p50</th><th>p99</th>"
      "<th>max</th></tr>\n";
  for (const auto& row : summary.latency) {
    html += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td></tr>\n",
        html_escape(row.name), row.ms.count, row.ms.p50, row.ms.p99, row.ms.max);
  }
  return html + "</table>\n";
}

std::string accuracy_table(const ChainSummary& summary) {
  if (summary.accuracy.empty()) return {};
  const auto pct = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.1f} %", *v * 100.0) : std::string("n/a");
  };
  std::string html =
      "<h2>Remaining length L: the chain against the mapping and the fixed "
      "length</h2>\n<table><tr>"
      "<th>whorl x epoch</th><th>cuts</th><th>chain MSAE (achieved vs true L)</th><th>mapping "
      "MSAE (planned vs "
      "true L)</th><th>fixed-length MSAE (training mean of L vs true L)</th><th>fruits left "
      "within 10 % of the "
      "target</th></tr>\n";
  for (const auto& row : summary.accuracy) {
    const std::string name =
        row.whorl == 0 ? std::string("all") : fmt::format("{} x {}", row.whorl, row.epoch);
    html += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0f} %</td></tr>\n", name,
        row.cuts, pct(row.chain_msae), pct(row.mapping_msae), pct(row.fixed_length_msae),
        row.fruits_on_target_fraction * 100.0);
  }
  return html + "</table>\n";
}

std::string rejection_table(const ChainSummary& summary) {
  if (summary.rejections.empty()) return {};
  std::string html =
      "<h2>Not completed, by cause</h2>\n<table><tr><th>cause (numbers as "
      "#)</th><th>status</th><th>stage</th>"
      "<th>tasks</th><th>example</th></tr>\n";
  for (const auto& g : summary.rejections) {
    html += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                        html_escape(g.pattern), g.status, g.stage, g.count, html_escape(g.example));
  }
  return html + "</table>\n";
}

template <typename Keep>
std::string figure_section(const std::vector<Figure>& figures, const std::string& title,
                           const Keep& keep) {
  std::string body;
  for (const auto& f : figures) {
    if (!keep(f.file)) continue;
    body += fmt::format(
        "<figure><a href=\"{0}\"><img src=\"{0}\" "
        "alt=\"{0}\"></a><figcaption>{1}</figcaption></figure>\n",
        f.file, html_escape(f.caption));
  }
  return body.empty() ? std::string() : "<h2>" + title + "</h2>\n" + body;
}

}  // namespace

void write_page(const std::filesystem::path& dir, const ChainSummary& summary,
                const std::vector<Figure>& figures, const std::string& recording_path,
                const std::string& summary_text, const std::vector<double>& moving_errors_mm) {
  std::string html = page_head(summary, recording_path, summary_text, moving_errors_mm);
  html += latency_table(summary);
  html += accuracy_table(summary);
  html += rejection_table(summary);
  html += figure_section(figures, "Camera frames",
                         [](const std::string& f) { return f.starts_with("frame_"); });
  html +=
      "<p>Drawn on each frame: spikelet outline (cyan), rachis outline (magenta), minimum-area "
      "rectangle (red box), "
      "detected bundling point (blue cross), bundling point in TaskParameters (blue circle), "
      "planned cut point "
      "from MetaParameters (yellow cross), the arm's final cut position (red circle).</p>\n";
  html +=
      figure_section(figures, "Paths", [](const std::string& f) { return f.starts_with("path_"); });
  html += figure_section(figures, "Errors and latency", [](const std::string& f) {
    return !f.starts_with("frame_") && !f.starts_with("path_");
  });
  html +=
      "<p>Figures: <code>summary.json</code> holds every number above. Plot data and the gnuplot "
      "script are in "
      "<code>plots/</code>.</p>\n</body></html>\n";
  write_file(dir / "index.html", html);
}

}  // namespace datethin::report
