#include "datethin/learning/plot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace datethin::learning {
namespace fs = std::filesystem;
namespace {

/// A gnuplot single-quoted string: no escapes inside, a quote is doubled.
std::string gp_string(std::string_view s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// A field of a gnuplot data file: double-quoted, so names with blanks stay one column.
std::string field(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? '\'' : c;
  return out + "\"";
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw PlotError(path.string() + ": cannot write");
}

PlotFiles files_for(const fs::path& dir, const std::string& stem) {
  if (stem.empty() || stem.find('/') != std::string::npos)
    throw std::invalid_argument("plot stem must be a plain file name, not '" + stem + "'");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw PlotError(dir.string() + ": cannot create the plot folder: " + ec.message());
  return {dir / (stem + ".dat"), dir / (stem + ".gp"), dir / (stem + ".png")};
}

/// The lines every script starts with: what it is, how to re-plot, the terminal and the output.
std::string preamble(const PlotFiles& f, const std::string& what, int width, int height,
                     const std::string& title) {
  std::ostringstream s;
  s << "# " << what << "\n"
    << "# Written by datethin::learning (datethin-learn analyze). Re-plot in this folder: gnuplot "
    << f.script.filename().string() << "\n"
    << "# Data: " << f.data.filename().string() << "\n"
    << "set terminal pngcairo noenhanced size " << width << "," << height
    << " font 'DejaVu Sans,12'\n"
    << "set output " << gp_string(f.png.filename().string()) << "\n"
    << "set datafile missing 'nan'\n"
    << "set title " << gp_string(title) << "\n";
  return s.str();
}

char* const* argv_of(std::vector<std::string>& args, std::vector<char*>& storage) {
  storage.clear();
  for (auto& a : args) storage.push_back(a.data());
  storage.push_back(nullptr);
  return storage.data();
}

}  // namespace

std::optional<fs::path> find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string_view rest = path != nullptr ? path : "/usr/bin:/bin";
  while (true) {
    const auto colon = rest.find(':');
    const std::string_view entry = rest.substr(0, colon);
    if (!entry.empty()) {
      const fs::path candidate = fs::path(entry) / "gnuplot";
      if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
    }
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

void render_plot(const PlotFiles& plot) {
  const auto gnuplot = find_gnuplot();
  if (!gnuplot) {
    throw PlotError(plot.script.string() +
                    ": gnuplot is not on PATH (Debian package gnuplot-nox, installed by "
                    "deploy/install-deps.sh); the data and the script are written, run `gnuplot " +
                    plot.script.filename().string() + "` in " + plot.script.parent_path().string() +
                    " to make " + plot.png.filename().string());
  }
  std::error_code ec;
  fs::remove(plot.png, ec);  // a PNG left from an earlier run must not pass for this one
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0)
    throw PlotError(std::string("render_plot: pipe: ") + std::strerror(errno));
  // Everything the child needs is prepared before fork (only async-signal-safe calls after it).
  std::string dir =
      plot.script.parent_path().empty() ? std::string(".") : plot.script.parent_path().string();
  std::vector<std::string> args = {gnuplot->string(), plot.script.filename().string()};
  std::vector<char*> storage;
  char* const* argv = argv_of(args, storage);
  const std::string program = gnuplot->string();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw PlotError(std::string("render_plot: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execv(program.c_str(), argv);
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    output.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    const std::string how = WIFEXITED(status)
                                ? "exited with " + std::to_string(WEXITSTATUS(status))
                                : "was killed by signal " + std::to_string(WTERMSIG(status));
    throw PlotError(plot.script.string() + ": gnuplot " + how +
                    (output.empty() ? "" : ": " + output));
  }
  if (!fs::exists(plot.png) || fs::file_size(plot.png) == 0) {
    throw PlotError(plot.script.string() + ": gnuplot wrote no " + plot.png.filename().string() +
                    (output.empty() ? "" : ": " + output));
  }
}

PlotFiles write_variance_plot(const PcaResult& pca, const fs::path& dir, const std::string& stem,
                              const std::string& title) {
  const PlotFiles f = files_for(dir, stem);
  const Eigen::Index n = pca.explained_variance.size();
  if (n == 0) throw std::invalid_argument("write_variance_plot: no components");
  std::ostringstream data;
  data.precision(9);
  data << "# component explained_variance ratio cumulative_ratio\n";
  for (Eigen::Index k = 0; k < n; ++k) {
    data << k + 1 << " " << pca.explained_variance(k) << " " << pca.explained_variance_ratio(k)
         << " " << pca.cumulative_variance_ratio(k) << "\n";
  }
  write_file(f.data, data.str());

  std::ostringstream gp;
  gp << preamble(f,
                 "Thesis figure 11 / 15A: explained variance share per principal component and the "
                 "cumulative share",
                 1000, 700, title)
     << "set xlabel 'principal component'\n"
     << "set ylabel 'share of the total variance'\n"
     << "set xrange [0.4:" << n << ".6]\n"
     << "set yrange [0:1.08]\n"
     << "set xtics 1\n"
     << "set ytics 0.1\n"
     << "set grid ytics lc rgb '#dddddd'\n"
     << "set key center right box opaque\n"
     << "set style fill solid 0.75 border lc rgb '#333333'\n"
     << "set boxwidth 0.6\n"
     << "data = " << gp_string(f.data.filename().string()) << "\n"
     << "plot data using 1:3 with boxes lc rgb '#1f77b4' title 'explained (per component)', \\\n"
     << "     data using 1:3:(sprintf('%.1f %%', 100*$3)) with labels offset 0,0.8 font ',10' "
        "notitle, \\\n"
     << "     data using 1:4 with linespoints lw 2 pt 7 ps 1.2 lc rgb '#d62728' title "
        "'cumulative', \\\n"
     << "     0.95 with lines dt 2 lw 1.5 lc rgb '#555555' title '95 % of the variance'\n";
  write_file(f.script, gp.str());
  return f;
}

PlotFiles write_loadings_plot(const PcaResult& pca, const fs::path& dir, const std::string& stem,
                              int components, const std::string& title) {
  const PlotFiles f = files_for(dir, stem);
  const Eigen::Index parameters = pca.loadings.cols();
  if (pca.loadings.rows() == 0 || parameters == 0)
    throw std::invalid_argument("write_loadings_plot: no loadings");
  if (static_cast<std::size_t>(parameters) != pca.parameter_names.size())
    throw std::invalid_argument("write_loadings_plot: parameter names do not match the loadings");
  const Eigen::Index shown = components <= 0
                                 ? pca.loadings.rows()
                                 : std::min<Eigen::Index>(components, pca.loadings.rows());
  std::ostringstream data;
  data.precision(9);
  data << "component";
  for (const auto& name : pca.parameter_names) data << " " << field(name);
  data << "\n";
  for (Eigen::Index k = 0; k < shown; ++k) {
    char label[48];
    std::snprintf(label, sizeof label, "PC%d (%.0f %%)", static_cast<int>(k + 1),
                  100.0 * pca.explained_variance_ratio(k));
    data << field(label);
    for (Eigen::Index c = 0; c < parameters; ++c) data << " " << pca.loadings(k, c);
    data << "\n";
  }
  write_file(f.data, data.str());

  std::ostringstream gp;
  gp << preamble(f,
                 "Thesis figure 12 / 15B: weight of each parameter in each principal component "
                 "(unit eigenvectors)",
                 1100, 700, title)
     << "set xlabel 'principal component (share of the variance)'\n"
     << "set ylabel 'loading (weight of the parameter)'\n"
     << "set yrange [-1.05:1.05]\n"
     << "set ytics 0.25\n"
     << "set grid ytics lc rgb '#dddddd'\n"
     << "set xzeroaxis lt -1\n"
     << "set key outside right top title 'parameter'\n"
     << "set style data histogram\n"
     << "set style histogram clustered gap 1\n"
     << "set style fill solid 0.85 border lc rgb '#333333'\n"
     << "set boxwidth 0.9\n"
     << "data = " << gp_string(f.data.filename().string()) << "\n"
     << "plot for [c=2:" << parameters + 1 << "] data using c:xtic(1) title columnheader(c)\n";
  write_file(f.script, gp.str());
  return f;
}

PlotFiles write_scatter3d_plot(const Eigen::MatrixXd& points, const fs::path& dir,
                               const std::string& stem, const std::string& title,
                               const std::array<std::string, 3>& axis_labels) {
  if (points.cols() < 3)
    throw std::invalid_argument("write_scatter3d_plot: need at least 3 columns, got " +
                                std::to_string(points.cols()));
  if (points.rows() == 0) throw std::invalid_argument("write_scatter3d_plot: no points");
  const PlotFiles f = files_for(dir, stem);
  std::ostringstream data;
  data.precision(9);
  data << "# " << axis_labels[0] << " " << axis_labels[1] << " " << axis_labels[2] << "\n";
  for (Eigen::Index r = 0; r < points.rows(); ++r)
    data << points(r, 0) << " " << points(r, 1) << " " << points(r, 2) << "\n";
  write_file(f.data, data.str());

  std::ostringstream gp;
  gp << preamble(f,
                 "Thesis figure 13 / 15C-D: 3-D scatter of the tuples in the first three "
                 "coordinates; colour = the third",
                 1000, 800, title)
     << "set xlabel " << gp_string(axis_labels[0]) << " offset 0,-1\n"
     << "set ylabel " << gp_string(axis_labels[1]) << " offset 1,-1\n"
     << "set zlabel " << gp_string(axis_labels[2]) << " rotate parallel offset -1,0\n"
     << "set cblabel " << gp_string(axis_labels[2]) << "\n"
     << "set view 62, 35, 1, 1\n"
     << "set xyplane relative 0\n"
     << "set grid x y z vertical lc rgb '#dddddd'\n"
     << "set border 4095 lc rgb '#555555'\n"
     << "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 "
        "'#fde725')\n"
     << "set colorbox vertical\n"
     << "unset key\n"
     << "splot " << gp_string(f.data.filename().string())
     << " using 1:2:3:3 with points pt 7 ps 0.7 palette\n";
  write_file(f.script, gp.str());
  return f;
}

}  // namespace datethin::learning
