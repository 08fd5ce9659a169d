#include "plot.h"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <gnuplot-iostream.h>
#include <sstream>
#include <sys/stat.h>
#include <tuple>

namespace catenary::sim {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    const char a = s[s.size() - suffix.size() + i];
    if (std::tolower(static_cast<unsigned char>(a)) != suffix[i]) return false;
  }
  return true;
}

// A gnuplot single-quoted string: only ' needs escaping, by doubling it.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') out += "''";
    else out += ch;
  }
  return out + "'";
}

// A shell single-quoted word.
std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') out += "'\\''";
    else out += ch;
  }
  return out + "'";
}

// A length in mm for a label: whole millimetres unless smaller than 10 mm.
std::string fixed_mm(double mm) {
  char buf[32];
  std::snprintf(buf, sizeof buf, mm < 10 ? "%.1f" : "%.0f", mm);
  return buf;
}

std::string read_all(const std::string& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string plot_terminal(const std::string& file) {
  if (ends_with(file, ".png")) return "pngcairo enhanced size 1000,1000 font 'Sans,11'";
  if (ends_with(file, ".svg")) return "svg enhanced size 1000,1000 font 'Sans,11' background rgb 'white'";
  return {};
}

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    std::string candidate = dir.empty() ? std::string(".") : dir;
    candidate.append("/gnuplot");
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

namespace {

// Runs gnuplot with `script` writing into `file`: its messages go to a temporary file so that
// they can be reported, its stdout to /dev/null so that nothing mixes into the tool's own
// (JSON) output. Empty on success, else what went wrong.
template <class Script>
std::string draw(const std::string& file, Script script) {
  const std::string terminal = plot_terminal(file);
  if (terminal.empty()) return "the plot file must end in .png or .svg: " + file;
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty()) return "gnuplot was not found on PATH (Debian: apt-get install gnuplot-nox)";
  char log_name[] = "/tmp/catenary-sim-gnuplot-XXXXXX";
  const int fd = ::mkstemp(log_name);
  if (fd < 0) return "cannot create a temporary file for gnuplot's messages";
  ::close(fd);
  const std::string log = log_name;
  std::remove(file.c_str());  // so that a stale figure is never taken for a new one
  try {
    Gnuplot gp(shell_quoted(gnuplot) + " >/dev/null 2>" + shell_quoted(log));
    gp << "set terminal " << terminal << "\n"
       << "set output " << quoted(file) << "\n"
       << "set encoding utf8\n";
    script(gp);
    gp << "unset multiplot\nset output\nexit\n";
  } catch (const std::exception& e) {
    std::remove(log.c_str());
    return std::string("cannot run gnuplot: ") + e.what();
  }
  // Gnuplot's destructor has closed the pipe and waited for gnuplot.
  std::string messages = read_all(log);
  std::remove(log.c_str());
  while (!messages.empty() && (messages.back() == '\n' || messages.back() == ' ')) messages.pop_back();
  struct stat st {};
  const bool written = ::stat(file.c_str(), &st) == 0 && st.st_size > 0;
  if (!written || messages.find("rror") != std::string::npos)
    return "gnuplot did not draw " + file + (messages.empty() ? std::string() : ":\n" + messages);
  if (!messages.empty()) std::fprintf(stderr, "gnuplot: %s\n", messages.c_str());
  return {};
}

// The title and, under it, one line per note (the excitation and the settings), in a
// multiplot of `rows` panels that leaves room for them.
void header(Gnuplot& gp, const std::string& title, const std::vector<std::string>& notes, int rows) {
  const double top = 1.0 - 0.03 * double(notes.size() + 2);
  gp << "set multiplot layout " << rows << ",1 margins 0.08,0.80,0.07," << top << " spacing 0,0.09\n";
  gp << "set label 100 " << quoted(title) << " at screen 0.5,0.985 center font ',13' noenhanced\n";
  for (size_t i = 0; i < notes.size(); ++i)
    gp << "set label " << 101 + i << " " << quoted(notes[i]) << " at screen 0.5," << 0.985 - 0.028 * double(i + 1)
       << " center font ',10' noenhanced\n";
}

}  // namespace

std::string plot_sweep(const std::string& file, const SweepPlotData& d) {
  std::vector<std::tuple<double, double>> amp, f1, f2;
  for (size_t i = 0; i < d.b.size(); ++i) {
    amp.emplace_back(d.b[i], d.max_amp_mm[i]);
    f1.emplace_back(d.b[i], d.f1_hz[i]);
    if (i < d.f2_hz.size()) f2.emplace_back(d.b[i], d.f2_hz[i]);
  }
  const double b_lo = d.b.front(), b_hi = d.b.back();
  const double pad = b_hi > b_lo ? 0.03 * (b_hi - b_lo) : 0.01;
  double f_top = 0;
  for (double f : d.f1_hz) f_top = std::max(f_top, f);
  for (double f : d.f2_hz) f_top = std::max(f_top, f);
  return draw(file, [&](Gnuplot& gp) {
    header(gp, d.title, d.notes, 2);
    gp << "set grid\n"
       << "set xrange [" << b_lo - pad << ":" << b_hi + pad << "]\n"
       << "set key top right box opaque\n"
       << "set xlabel 'tension imbalance coefficient b'\n";
    // (a) Maximum midspan amplitude against b (paper Fig. 10).
    gp << "set title '(a) maximum amplitude of the catenary over the trip'\n"
       << "set ylabel 'maximum amplitude (mm)'\n"
       << "set yrange [0:*]\n"
       << "set label 1 " << "\"" << fixed_mm(d.half_spacing_mm) << " mm: collision\\n(half the clear spacing)\""
       << " at graph 1.01, first " << d.half_spacing_mm << " left front\n"
       << "plot '-' using 1:2 with linespoints lw 2 pt 7 ps 0.6 lc rgb '#c0392b' title 'max |y| at midspan', "
       << d.half_spacing_mm << " with lines dt 2 lw 2 lc rgb 'black' title 'half clear spacing'\n";
    gp.send1d(amp);
    gp << "unset label 1\n";
    // (b) f1 (and f2) against b with the harmonics m f_rot in view (paper Fig. 9(b)).
    gp << "set title '(b) natural frequencies at cruise and the excitation harmonics m f_{rot}'\n"
       << "set ylabel 'frequency (Hz)'\n"
       << "set yrange [0:" << f_top * 1.15 << "]\n"
       << "set key bottom right box opaque\n";
    for (size_t m = 0; m < d.harmonics_hz.size(); ++m) {
      if (d.harmonics_hz[m] > f_top * 1.15) break;
      char text[96];
      std::snprintf(text, sizeof text, "%zu f_{rot} = %.3f Hz", m + 1, d.harmonics_hz[m]);
      gp << "set label " << 10 + m << " " << quoted(text) << " at graph 1.01, first " << d.harmonics_hz[m]
         << " left front tc rgb 'gray20'\n";
    }
    gp << "plot '-' using 1:2 with linespoints lw 2 pt 7 ps 0.6 lc rgb '#2e86c1' title 'f_1'";
    if (!f2.empty()) gp << ", '-' using 1:2 with linespoints lw 2 pt 5 ps 0.6 lc rgb '#27ae60' title 'f_2'";
    for (size_t m = 0; m < d.harmonics_hz.size(); ++m) {
      if (d.harmonics_hz[m] > f_top * 1.15) break;
      gp << ", " << d.harmonics_hz[m] << " with lines dt 3 lw 1.5 lc rgb 'gray40' "
         << (m == 0 ? "title 'harmonics m f_{rot}'" : "notitle");
    }
    gp << "\n";
    gp.send1d(f1);
    if (!f2.empty()) gp.send1d(f2);
  });
}

std::string plot_envelope(const std::string& file, const EnvelopePlotData& d) {
  const char* colours[] = {"#c0392b", "#2e86c1", "#27ae60", "#8e44ad", "#d35400", "#16a085", "#2c3e50", "#7f8c8d"};
  auto colour = [&](size_t i) { return std::string(colours[i % 8]); };
  return draw(file, [&](Gnuplot& gp) {
    header(gp, d.title, d.notes, 2);
    gp << "set grid\n"
       << "set xrange [" << d.speeds.front() << ":" << d.speeds.back() << "]\n"
       << "set xlabel 'cruise speed (m/s)'\n"
       << "set key top left box opaque\n";
    for (size_t i = 0; i < d.safe_speeds.size(); ++i)
      gp << "set object " << 1 + i << " rect from first " << d.safe_speeds[i].first << ", graph 0 to first "
         << d.safe_speeds[i].second << ", graph 1 behind fc rgb '#27ae60' fs transparent solid 0.12 noborder\n";
    // (a) each catenary's worst amplitude over its band.
    gp << "set title '(a) worst amplitude of each catenary over its b band (shaded: speeds within every limit)'\n"
       << "set ylabel 'maximum amplitude (mm)'\n"
       << "set yrange [0:*]\n";
    gp << "plot " << d.amplitude_warning_mm << " with lines dt 2 lw 2 lc rgb 'black' title 'amplitude warning'";
    for (size_t k = 0; k < d.catenaries.size(); ++k)
      gp << ", '-' using 1:2 with lines lw 2 lc rgb '" << colour(k) << "' title '" << d.catenaries[k] << "# empty'"
         << ", '-' using 1:2 with lines lw 2 dt 4 lc rgb '" << colour(k) << "' title '" << d.catenaries[k] << "# full'";
    gp << "\n";
    for (size_t k = 0; k < d.catenaries.size(); ++k) {
      std::vector<std::tuple<double, double>> e, f;
      for (size_t i = 0; i < d.speeds.size(); ++i) {  // no point at the critical speed (+inf)
        if (std::isfinite(d.empty_mm[k][i])) e.emplace_back(d.speeds[i], d.empty_mm[k][i]);
        if (std::isfinite(d.full_mm[k][i])) f.emplace_back(d.speeds[i], d.full_mm[k][i]);
      }
      gp.send1d(e);
      gp.send1d(f);
    }
    // (b) each adjacent pair as a share of the clear spacing.
    gp << "set title '(b) adjacent pairs: sum of the two amplitudes as a share of the clear spacing'\n"
       << "set ylabel 'share of the clear spacing (%)'\n";
    gp << "plot " << d.collision_warning_pct << " with lines dt 2 lw 2 lc rgb 'black' title 'collision warning'";
    for (size_t p = 0; p < d.pair_empty_pct.size(); ++p)
      gp << ", '-' using 1:2 with lines lw 2 lc rgb '" << colour(p) << "' title '" << d.catenaries[p] << "#-"
         << d.catenaries[p + 1] << "# empty', '-' using 1:2 with lines lw 2 dt 4 lc rgb '" << colour(p) << "' title '"
         << d.catenaries[p] << "#-" << d.catenaries[p + 1] << "# full'";
    gp << "\n";
    for (size_t p = 0; p < d.pair_empty_pct.size(); ++p) {
      std::vector<std::tuple<double, double>> e, f;
      for (size_t i = 0; i < d.speeds.size(); ++i) {
        if (std::isfinite(d.pair_empty_pct[p][i])) e.emplace_back(d.speeds[i], d.pair_empty_pct[p][i]);
        if (std::isfinite(d.pair_full_pct[p][i])) f.emplace_back(d.speeds[i], d.pair_full_pct[p][i]);
      }
      gp.send1d(e);
      gp.send1d(f);
    }
  });
}

}  // namespace catenary::sim
