#include "tools/busrange/report/report_writer.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "tools/busrange/extract/regen_extract.hpp"

extern char** environ;

namespace busrange::cli {
namespace {

namespace fs = std::filesystem;
namespace metrics = sim::metrics;

constexpr const char* kMarker = ".busrange-report";
constexpr std::size_t kMaxPlotPoints = 20000;  // per curve: finer than the figure's pixels
constexpr int kHistogramBins = 40;
constexpr const char* kNetworkSection = "/network";  // no log's name holds a '/'


struct Figure {
  std::string name;     // NAME.png, NAME.gp; data files named in `data`
  std::string title;    // the caption
  std::vector<std::string> data;
  std::string section;  // the log's name, or kNetworkSection
};

// An output of the report: a new file, or a regular file the report may rewrite; never a
// link (it would write through it, out of the folder) nor anything else.
bool writable(const std::string& path, std::string& error) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::exists(st) || fs::is_regular_file(st)) return true;
  error = path + ": exists and is not a regular file (a link?); refusing to write through it";
  return false;
}

// A data file: a '#' header of column names, tab-separated rows; an empty field is a missing
// value (gnuplot skips it).
class DataFile {
 public:
  explicit DataFile(const std::string& path) : path_(path), ok_(writable(path, refused_)) {
    if (ok_) out_.open(path);
  }
  void header(std::initializer_list<const char*> names) {
    out_ << '#';
    const char* sep = "";
    for (const char* n : names) {
      out_ << sep << n;
      sep = "\t";
    }
    out_ << '\n';
  }
  DataFile& operator<<(double v) {
    if (!first_) out_ << '\t';
    first_ = false;
    if (std::isfinite(v)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9g", v);  // a float exactly: PBM = PIML is checked on the traces
      out_ << buf;
    }
    return *this;
  }
  void end_row() {
    out_ << '\n';
    first_ = true;
  }
  bool close(std::string& error) {
    if (!ok_) {
      error = refused_;
      return false;
    }
    out_.close();
    if (!out_) error = path_ + ": cannot write";
    return static_cast<bool>(out_);
  }

 private:
  std::string path_;
  std::string refused_;
  bool ok_;
  std::ofstream out_;
  bool first_ = true;
};

// Text for a gnuplot script: control characters become spaces. A newline in a title (a log's
// file name can hold one) would start a new script line, and a line "!cmd" runs a shell.
std::string gp_text(const std::string& s) {
  std::string out;
  for (char c : s) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? ' ' : c;
  return out;
}

std::string gp_quote(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char c : gp_text(s)) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string script_head(const std::string& name, const std::string& title, const char* xlabel, const char* ylabel) {
  std::ostringstream s;
  s << "# busrange report: " << gp_text(title) << " (drawn from the data file(s) beside it: gnuplot " << name << ".gp)\n"
    << "set terminal pngcairo size " << kFigureWidth_px << "," << kFigureHeight_px << " font ',10'\n"
    << "set output " << gp_quote(name + ".png") << "\n"
    << "set datafile separator '\\t'\n"
    << "set termoption noenhanced\nset grid\nset key top right\n"
    << "set title " << gp_quote(title) << " noenhanced\n"
    << "set xlabel " << gp_quote(xlabel) << "\nset ylabel " << gp_quote(ylabel) << "\n";
  return s.str();
}

bool write_text(const std::string& path, const std::string& text, std::string& error) {
  if (!writable(path, error)) return false;
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) error = path + ": cannot write";
  return static_cast<bool>(out);
}

std::size_t stride_for(std::size_t n) { return std::max<std::size_t>(1, (n + kMaxPlotPoints - 1) / kMaxPlotPoints); }

// The traces of a log: every tick's estimate joined with the scored sample of the same
// time (none on a tick the app ran on its model current).
bool write_traces(const ReportLog& log, const std::string& dir, std::vector<Figure>& figures, std::string& error) {
  const std::string data = log.name + ".traces.dat";
  DataFile f(dir + "/" + data);
  f.header({"time_s", "measured_A", "pbm_A", "piml_A", "measured_V", "pbm_model_V", "piml_model_V", "true_soc_pct",
            "estimated_soc_pct", "pbm_model_soc_pct", "piml_model_soc_pct", "accel_m_s2", "speed_m_s"});
  const auto& e = log.pbm.estimates;
  const auto& ep = log.piml.estimates;
  const auto& a = log.pbm.samples;
  const auto& b = log.piml.samples;
  const std::size_t stride = stride_for(e.size());
  std::size_t ia = 0, ib = 0;
  const double nan = std::nan("");
  for (std::size_t k = 0; k < e.size() && k < ep.size(); ++k) {
    const double t = e[k].time_s;
    while (ia < a.size() && a[ia].time_s < t) ++ia;
    while (ib < b.size() && b[ib].time_s < t) ++ib;
    if (k % stride != 0) continue;
    const bool have_a = ia < a.size() && a[ia].time_s == t;
    const bool have_b = ib < b.size() && b[ib].time_s == t;
    f << t << (have_a ? a[ia].battery_current_A : nan) << (have_a ? a[ia].predicted_current_A : nan)
      << (have_b ? b[ib].predicted_current_A : nan) << (have_a ? a[ia].battery_voltage_V : nan)
      << e[k].model_voltage_V << ep[k].model_voltage_V << 100.0 * e[k].true_soc
      << (e[k].soc_valid ? 100.0 * e[k].soc : nan) << (have_a ? 100.0 * a[ia].predicted_soc : nan)
      << (have_b ? 100.0 * b[ib].predicted_soc : nan) << e[k].accel_m_s2 << (have_a ? a[ia].speed_m_s : nan);
    f.end_row();
  }
  if (!f.close(error)) return false;
  const std::string q = gp_quote(data);
  const auto add = [&](const char* suffix, const std::string& title, const char* ylabel, const std::string& plot) {
    const std::string name = log.name + "." + suffix;
    figures.push_back({name, title, {data}, log.name});
    return write_text(dir + "/" + name + ".gp", script_head(name, title, "time (s)", ylabel) + plot, error);
  };
  return add("current", log.name + ": battery current, measured and predicted", "battery current (A)",
             "plot " + q + " using 1:2 with lines lw 1 lc rgb '#444444' title 'measured', " + q +
                 " using 1:3 with lines lw 1 lc rgb '#d62728' title 'PBM (table)', " + q +
                 " using 1:4 with lines lw 1 lc rgb '#1f77b4' title 'PIML (network)'\n") &&
         add("soc", log.name + ": state of charge", "SoC (%)",
             "plot " + q + " using 1:8 with lines lw 2 lc rgb '#2ca02c' title 'true', " + q +
                 " using 1:9 with lines lw 1 lc rgb '#444444' title 'estimated (Est_Soc)', " + q +
                 " using 1:10 with lines lw 1 lc rgb '#d62728' title 'PBM model', " + q +
                 " using 1:11 with lines lw 1 lc rgb '#1f77b4' title 'PIML model'\n") &&
         add("voltage", log.name + ": battery voltage, measured and the model's", "voltage (V)",
             "plot " + q + " using 1:5 with lines lw 1 lc rgb '#444444' title 'measured', " + q +
                 " using 1:6 with lines lw 1 lc rgb '#d62728' title 'PBM model', " + q +
                 " using 1:7 with lines lw 1 lc rgb '#1f77b4' title 'PIML model'\n");
}

// A histogram of two error sets (PBM, PIML) in shares of their counts, over a symmetric range
// that holds 99.5 % of them.
bool write_histogram(const std::string& dir, const std::string& name, const std::string& section,
                     const std::string& title, const char* xlabel, const std::vector<double>& a,
                     const std::vector<double>& b, const char* a_title, const char* b_title,
                     std::vector<Figure>& figures, std::string& error) {
  if (a.empty() && b.empty()) return true;  // no figure without data
  std::vector<double> all_abs;
  for (const auto* v : {&a, &b}) {
    for (const double x : *v) all_abs.push_back(std::fabs(x));
  }
  std::sort(all_abs.begin(), all_abs.end());
  const double q = all_abs[static_cast<std::size_t>(0.995 * static_cast<double>(all_abs.size() - 1))];
  const double half = std::max(1.0, std::ceil(q / 10.0) * 10.0);
  const double width = 2.0 * half / kHistogramBins;
  std::vector<double> ca(kHistogramBins, 0.0), cb(kHistogramBins, 0.0);
  const auto fill = [&](const std::vector<double>& v, std::vector<double>& c) {
    for (const double x : v) {
      const long k = static_cast<long>(std::floor((x + half) / width));
      if (k >= 0 && k < kHistogramBins) c[static_cast<std::size_t>(k)] += 100.0 / static_cast<double>(v.size());
    }
  };
  fill(a, ca);
  fill(b, cb);
  const std::string data = name + ".dat";
  DataFile f(dir + "/" + data);
  f.header({"bin_centre", "pbm_share_pct", "piml_share_pct"});
  for (int k = 0; k < kHistogramBins; ++k) {
    f << (-half + (k + 0.5) * width) << ca[static_cast<std::size_t>(k)] << cb[static_cast<std::size_t>(k)];
    f.end_row();
  }
  if (!f.close(error)) return false;
  figures.push_back({name, title, {data}, section});
  const std::string qd = gp_quote(data);
  std::ostringstream plot;
  plot << "set style fill transparent solid 0.45 noborder\nset boxwidth " << width << " absolute\n"
       << "plot " << qd << " using 1:2 with boxes lc rgb '#d62728' title " << gp_quote(a_title) << ", " << qd
       << " using 1:3 with boxes lc rgb '#1f77b4' title " << gp_quote(b_title) << "\n";
  return write_text(dir + "/" + name + ".gp", script_head(name, title, xlabel, "share of ticks (%)") + plot.str(),
                    error);
}

bool write_error_histograms(const ReportLog& log, const std::string& dir, std::vector<Figure>& figures,
                            std::string& error) {
  const auto errors = [](const LogEvaluation& e, bool both_negative) {
    std::vector<double> v;
    for (const auto& s : e.samples) {
      if (!(s.battery_current_A < 0) || (both_negative && !(s.predicted_current_A < 0))) continue;
      v.push_back(s.battery_current_A - s.predicted_current_A);
    }
    return v;
  };
  return write_histogram(dir, log.name + ".negative_error", log.name,
                         log.name + ": negative-current error (measured < 0), measured - predicted",
                         "current error (A)", errors(log.pbm, false), errors(log.piml, false), "PBM (table)",
                         "PIML (network)", figures, error) &&
         write_histogram(dir, log.name + ".both_negative_error", log.name,
                         log.name + ": the filtered view, measured and predicted both < 0", "current error (A)",
                         errors(log.pbm, true), errors(log.piml, true), "PBM (table)", "PIML (network)", figures,
                         error);
}

bool write_range(const ReportLog& log, const std::string& dir, std::vector<Figure>& figures, std::string& error) {
  double total_a = 0, total_b = 0;
  const std::vector<metrics::RangeSample> a = range_samples(log.pbm, total_a);
  const std::vector<metrics::RangeSample> b = range_samples(log.piml, total_b);
  if (a.empty() || b.empty()) return true;
  const std::string data = log.name + ".range.dat";
  DataFile f(dir + "/" + data);
  f.header({"distance_km", "true_remaining_km", "pbm_range_km", "pbm_low_km", "pbm_high_km", "piml_range_km",
            "piml_low_km", "piml_high_km"});
  const std::size_t stride = stride_for(a.size());
  for (std::size_t k = 0; k < a.size() && k < b.size(); k += stride) {
    f << a[k].distance_km << a[k].true_remaining_km << a[k].predicted_range_km << a[k].low_km << a[k].high_km
      << b[k].predicted_range_km << b[k].low_km << b[k].high_km;
    f.end_row();
  }
  if (!f.close(error)) return false;
  const std::string name = log.name + ".range";
  const std::string title = log.name + ": remaining range, predicted (with its band) and true";
  figures.push_back({name, title, {data}, log.name});
  const std::string q = gp_quote(data);
  // Where scoring starts, as score() has it: 10 % of the distance driven (a range run drives its
  // whole range; a trip ends with charge left).
  const double driven_km = std::isfinite(log.pbm.estimates.back().true_distance_km)
                               ? log.pbm.estimates.back().true_distance_km
                               : total_a;
  char from[96];
  std::snprintf(from, sizeof from, "set arrow from %.6g, graph 0 to %.6g, graph 1 nohead dt 2 lc rgb '#888888'\n",
                metrics::kRangeErrorFrom * driven_km, metrics::kRangeErrorFrom * driven_km);
  return write_text(dir + "/" + name + ".gp",
                    script_head(name, title, "distance driven (km)", "remaining range (km)") + from +
                        "set style fill transparent solid 0.2 noborder\n" + "plot " + q +
                        " using 1:7:8 with filledcurves lc rgb '#1f77b4' title 'PIML band', " + q +
                        " using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'true', " + q +
                        " using 1:3 with lines lw 1 lc rgb '#d62728' title 'PBM', " + q +
                        " using 1:6 with lines lw 1 lc rgb '#1f77b4' title 'PIML'\n",
                    error);
}

bool write_route(const ReportLog& log, const std::string& dir, std::vector<Figure>& figures, std::string& error) {
  double km_a = 0, km_b = 0, end_a = 0, end_b = 0;
  const std::vector<metrics::RouteSample> a = route_samples(log.pbm, km_a, end_a);
  const std::vector<metrics::RouteSample> b = route_samples(log.piml, km_b, end_b);
  if (a.empty() || b.empty() || !std::isfinite(end_a)) return true;
  const std::string data = log.name + ".route.dat";
  DataFile f(dir + "/" + data);
  f.header({"driven_km", "pbm_end_soc_pct", "piml_end_soc_pct", "true_end_soc_pct"});
  const std::size_t stride = stride_for(std::max(a.size(), b.size()));
  for (std::size_t k = 0; k < a.size(); k += stride) {
    f << a[k].progress * km_a << 100.0 * a[k].predicted_end_soc << std::nan("") << 100.0 * end_a;
    f.end_row();
  }
  for (std::size_t k = 0; k < b.size(); k += stride) {
    f << b[k].progress * km_b << std::nan("") << 100.0 * b[k].predicted_end_soc << 100.0 * end_a;
    f.end_row();
  }
  if (!f.close(error)) return false;
  const std::string name = log.name + ".route";
  const std::string title = log.name + ": the route-end SoC, predicted over the route, and true";
  figures.push_back({name, title, {data}, log.name});
  const std::string q = gp_quote(data);
  return write_text(dir + "/" + name + ".gp",
                    script_head(name, title, "route driven (km)", "SoC at the route's end (%)") + "plot " + q +
                        " using 1:4 with lines lw 2 lc rgb '#2ca02c' title 'true', " + q +
                        " using 1:2 with points pt 7 ps 0.3 lc rgb '#d62728' title 'PBM', " + q +
                        " using 1:3 with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'PIML'\n",
                    error);
}

bool write_network_fit(const NetworkFit& fit, const std::string& dir, std::vector<Figure>& figures,
                       std::string& error) {
  if (fit.measured_kW.empty()) return true;
  const std::string data = "network.fit.dat";
  DataFile f(dir + "/" + data);
  f.header({"measured_kW", "piml_kW", "pbm_kW"});
  const std::size_t stride = stride_for(fit.measured_kW.size());
  double lo = 0;
  for (std::size_t k = 0; k < fit.measured_kW.size(); ++k) {
    lo = std::min({lo, fit.measured_kW[k], fit.piml_kW[k], fit.pbm_kW[k]});
    if (k % stride != 0) continue;
    f << fit.measured_kW[k] << fit.piml_kW[k] << fit.pbm_kW[k];
    f.end_row();
  }
  if (!f.close(error)) return false;
  const std::string title = "regen P_EM: the network and the table against the data (" + fit.source + ")";
  figures.push_back({"network.fit", title, {data}, kNetworkSection});
  const std::string q = gp_quote(data);
  char diagonal[96];
  std::snprintf(diagonal, sizeof diagonal, "set arrow from %.6g,%.6g to 0,0 nohead lc rgb '#2ca02c' lw 2\n", lo, lo);
  if (!write_text(dir + "/network.fit.gp",
                  script_head("network.fit", title, "measured P_EM (kW)", "predicted P_EM (kW)") + diagonal +
                      "set key top left\nplot " + q + " using 1:3 with points pt 7 ps 0.3 lc rgb '#d62728' title "
                      "'PBM (table)', " + q + " using 1:2 with points pt 7 ps 0.3 lc rgb '#1f77b4' title "
                      "'PIML (network)'\n",
                  error)) {
    return false;
  }
  std::vector<double> e_piml, e_pbm;
  for (std::size_t k = 0; k < fit.measured_kW.size(); ++k) {
    e_piml.push_back(fit.measured_kW[k] - fit.piml_kW[k]);
    e_pbm.push_back(fit.measured_kW[k] - fit.pbm_kW[k]);
  }
  return write_histogram(dir, "network.error", kNetworkSection, "regen P_EM error, measured - predicted (" + fit.source + ")",
                         "P_EM error (kW)", e_pbm, e_piml, "PBM (table)", "PIML (network)", figures, error);
}

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// A file the report writes: index.html, report.md, evaluate.json, or NAME.png/.gp/.dat with
// NAME of letters, digits, '_', '-' and '.' (no path, no hidden file).
bool is_report_file_name(const std::string& name) {
  if (name == "index.html" || name == "report.md" || name == "evaluate.json") return true;
  if (name.empty() || name[0] == '.' ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
          std::string::npos) {
    return false;
  }
  return ends_with(name, ".png") || ends_with(name, ".gp") || ends_with(name, ".dat");
}

bool gnuplot_on_path() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string dirs(path);
  for (std::size_t a = 0; a <= dirs.size();) {
    std::size_t b = dirs.find(':', a);
    if (b == std::string::npos) b = dirs.size();
    const std::string candidate = (b > a ? dirs.substr(a, b - a) : std::string(".")) + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    a = b + 1;
  }
  return false;
}

// Runs gnuplot on the scripts, in the folder. Returns kNotFound without gnuplot.
Status run_gnuplot(const std::string& dir, const std::vector<Figure>& figures, std::string& error) {
  if (figures.empty()) return Status::kOk;
  std::vector<std::string> args{"gnuplot"};
  for (const Figure& f : figures) args.push_back(f.name + ".gp");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    error = std::string("cannot run gnuplot (") + std::strerror(rc) +
            "): the report's figures need it (Debian: gnuplot-nox, which tools/setup-debian.sh installs)";
    return rc == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      error = std::string("waiting for gnuplot: ") + std::strerror(errno);
      return Status::kIoError;
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    error = "gnuplot failed on the scripts in " + dir + " (its messages are above)";
    return Status::kIoError;
  }
  for (const Figure& f : figures) {
    std::error_code ec;
    if (!fs::is_regular_file(dir + "/" + f.name + ".png", ec) || fs::file_size(dir + "/" + f.name + ".png", ec) == 0) {
      error = dir + "/" + f.name + ".png: gnuplot wrote no figure";
      return Status::kIoError;
    }
  }
  return Status::kOk;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void write_tables_md(std::ostringstream& md, const ReportLog& log) {
  md << "| metric | PBM (table) | PIML (network) | JSON key (per model) |\n|---|---:|---:|---|\n";
  for (const TableRow& r : table_rows(log.scores)) {
    md << "| " << r.label << " | " << metric_text(r.pbm, r.format) << " | " << metric_text(r.piml, r.format)
       << " | `" << r.json_key << "` |\n";
  }
  const ModelScore& p = log.scores.pbm;
  for (const metrics::Metric* m : {&p.soc.error_pp, &p.range.max_abs_error_pct, &p.route.max_abs_error_pp}) {
    if (!m->available) md << "\n- n/a: " << m->reason;
  }
  md << "\n\nMeasured: " << metric_text(p.energy.distance_km, "%.3f") << " km, consumed "
     << metric_text(p.energy.consumed.measured.kWh_per_mi, "%.4f") << " kWh/mi, regenerated "
     << metric_text(p.energy.regenerated.measured.kWh_per_mi, "%.4f") << " kWh/mi.\n";
}

void write_tables_html(std::ostringstream& h, const ReportLog& log) {
  h << "<table>\n<tr><th>metric</th><th>PBM (table)</th><th>PIML (network)</th></tr>\n";
  for (const TableRow& r : table_rows(log.scores)) {
    h << "<tr><td>" << html_escape(r.label) << "</td><td>" << metric_text(r.pbm, r.format) << "</td><td>"
      << metric_text(r.piml, r.format) << "</td></tr>\n";
  }
  h << "</table>\n";
  const ModelScore& p = log.scores.pbm;
  for (const metrics::Metric* m : {&p.soc.error_pp, &p.range.max_abs_error_pct, &p.route.max_abs_error_pp}) {
    if (!m->available) h << "<p class=\"na\">n/a: " << html_escape(m->reason) << "</p>\n";
  }
}

void write_figures(std::ostringstream& md, std::ostringstream& h, const std::vector<Figure>& figures,
                   const std::string& section) {
  for (const Figure& f : figures) {
    if (f.section != section) continue;
    md << "\n![" << f.title << "](" << f.name << ".png)\n\n*" << f.title << "* (data: ";
    h << "<figure><img src=\"" << f.name << ".png\" width=\"" << kFigureWidth_px << "\" alt=\""
      << html_escape(f.title) << "\"><figcaption>" << html_escape(f.title) << " (data: ";
    for (const std::string& d : f.data) {
      md << "[" << d << "](" << d << "), ";
      h << "<a href=\"" << d << "\">" << d << "</a>, ";
    }
    md << "script: [" << f.name << ".gp](" << f.name << ".gp))\n";
    h << "script: <a href=\"" << f.name << ".gp\">" << f.name << ".gp</a>)</figcaption></figure>\n";
  }
}

}  // namespace

Status check_report_folder(const std::string& dir, std::string& error) {
  if (dir.empty()) {
    error = "no report folder given";
    return Status::kInvalidArgument;
  }
  // Nothing is removed or written before gnuplot is known to be there: a failed report must
  // not have destroyed the earlier one.
  if (!gnuplot_on_path()) {
    error = "gnuplot is not on the PATH: the report's figures need it (Debian: gnuplot-nox, which "
            "tools/setup-debian.sh installs); nothing was written";
    return Status::kNotFound;
  }
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      error = dir + ": exists and is not a folder";
      return Status::kInvalidArgument;
    }
    if (!fs::is_empty(dir, ec) && !fs::exists(fs::symlink_status(dir + "/" + kMarker, ec))) {
      error = dir + ": a folder with other files in it (not an earlier report); give a new or empty folder";
      return Status::kInvalidArgument;
    }
  }
  if (!writable(dir + "/" + kMarker, error)) return Status::kInvalidArgument;
  return Status::kOk;
}

Status write_report(const ReportInput& in, const std::string& dir, std::string& error,
                    const std::function<void(const std::string&)>& progress) {
  const auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (const Status st = check_report_folder(dir, error); st != Status::kOk) return st;
  std::error_code ec;
  if (!fs::exists(dir, ec) && !fs::create_directories(dir, ec)) {
    error = dir + ": cannot create the folder: " + ec.message();
    return Status::kIoError;
  }
  // An earlier report's files go first (its marker lists them), so that none is left stale: only
  // names of the kinds the report writes, in the folder itself, and only regular files (a log or
  // truth the marker names is never removed, nor anything through a link).
  if (std::ifstream manifest(dir + "/" + kMarker); manifest) {
    std::string line;
    std::getline(manifest, line);  // the header line
    while (std::getline(manifest, line)) {
      if (!is_report_file_name(line)) continue;
      std::error_code rm_ec;
      if (fs::is_regular_file(fs::symlink_status(dir + "/" + line, rm_ec))) fs::remove(dir + "/" + line, rm_ec);
    }
  }
  if (!write_text(dir + "/" + kMarker, "busrange report folder (being written)\n", error)) return Status::kIoError;
  for (const ReportLog& log : in.logs) {
    if (log.name.empty() ||
        log.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
            std::string::npos) {
      error = "report: '" + log.name + "' is not a file-name stem (letters, digits, _ and -)";
      return Status::kInvalidArgument;
    }
  }

  std::vector<Figure> figures;
  for (const ReportLog& log : in.logs) {
    say("report: data and scripts of " + log.name);
    if (!write_traces(log, dir, figures, error) || !write_error_histograms(log, dir, figures, error) ||
        !write_range(log, dir, figures, error) || !write_route(log, dir, figures, error)) {
      return Status::kIoError;
    }
  }
  if (!write_network_fit(in.fit, dir, figures, error)) return Status::kIoError;
  std::ostringstream manifest;
  manifest << "busrange report folder: busrange report may rewrite it and removes these files first\n"
           << "index.html\nreport.md\nevaluate.json\n";
  for (const Figure& f : figures) {
    manifest << f.name << ".png\n" << f.name << ".gp\n";
    for (const std::string& d : f.data) manifest << d << "\n";
  }
  if (!write_text(dir + "/" + kMarker, manifest.str(), error)) return Status::kIoError;
  say("report: gnuplot draws " + std::to_string(figures.size()) + " figures");
  if (const Status s = run_gnuplot(dir, figures, error); s != Status::kOk) return s;

  std::ostringstream md, h;
  md << "# " << in.title << "\n\n";
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(in.title)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:2px 8px}td:nth-child(n+2){text-align:right}figure{margin:1em 0}"
       "img{max-width:100%}.na{color:#666}</style></head><body>\n<h1>"
    << html_escape(in.title) << "</h1>\n<ul>\n";
  for (const std::string& line : in.setup_lines) {
    md << "- " << line << "\n";
    h << "<li>" << html_escape(line) << "</li>\n";
  }
  md << "\nThe numbers are `busrange evaluate --json`'s ([evaluate.json](evaluate.json)); the metrics are defined "
        "in the project's docs/metrics.md. error = measured - predicted.\n";
  h << "</ul>\n<p>The numbers are <code>busrange evaluate --json</code>'s (<a href=\"evaluate.json\">evaluate.json</a>"
       "); the text report: <a href=\"report.md\">report.md</a>. error = measured - predicted.</p>\n";
  for (const ReportLog& log : in.logs) {
    md << "\n## " << log.name << "\n\n" << log.scores.log
       << (log.scores.truth.empty() ? std::string(" (no truth)") : " against " + log.scores.truth) << "\n\n";
    h << "<h2>" << html_escape(log.name) << "</h2>\n<p>" << html_escape(log.scores.log)
      << html_escape(log.scores.truth.empty() ? std::string(" (no truth)") : " against " + log.scores.truth)
      << "</p>\n";
    write_tables_md(md, log);
    write_tables_html(h, log);
    write_figures(md, h, figures, log.name);
  }
  if (!in.fit.measured_kW.empty()) {
    md << "\n## The network against the data\n\n" << in.fit.measured_kW.size() << " regen samples (" << in.fit.source
       << ").\n";
    h << "<h2>The network against the data</h2>\n<p>" << in.fit.measured_kW.size() << " regen samples ("
      << html_escape(in.fit.source) << ").</p>\n";
    write_figures(md, h, figures, kNetworkSection);
  }
  h << "</body></html>\n";
  if (!write_text(dir + "/report.md", md.str(), error) || !write_text(dir + "/index.html", h.str(), error) ||
      !write_text(dir + "/evaluate.json", in.evaluate_json + "\n", error)) {
    return Status::kIoError;
  }
  say("report: " + dir + "/index.html");
  return Status::kOk;
}

Status network_fit(const std::vector<std::string>& logs, const std::vector<std::string>& truths,
                   const VehicleParams& vehicle, const model::RegenNetworkRef<app::Scalar>& network,
                   std::size_t network_inputs, NetworkFit& out, std::string& error) {
  out = NetworkFit{};
  extract::ExtractOptions o;
  o.vehicle = vehicle;
  o.inputs = network_inputs == 3 ? extract::InputSet::kThesis
             : network_inputs == 4 ? extract::InputSet::kSoc
                                   : extract::InputSet::kExtended;
  o.decel_threshold_m_s2 = -0.01;  // every regen tick, as the network is applied (docs/nn.md)
  o.decel_count = 1;
  const model::RegenBlock<app::Scalar> piml(vehicle, network);
  std::string names;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    extract::LogResult r;
    if (const Status s = extract::extract_log(logs[i], i < truths.size() ? truths[i] : "", o, r, error);
        s != Status::kOk) {
      return s;
    }
    for (const extract::Sample& s : r.samples) {
      const model::RegenInputs<double>& d = s.regen_inputs;
      const model::RegenInputs<app::Scalar> x{static_cast<app::Scalar>(d.motor_torque_Nm),
                                             static_cast<app::Scalar>(d.motor_speed_rad_s),
                                             static_cast<app::Scalar>(d.willans_efficiency),
                                             static_cast<app::Scalar>(d.soc),
                                             static_cast<app::Scalar>(d.battery_temperature_C)};
      out.measured_kW.push_back(s.p_em_W * 1e-3);
      out.piml_kW.push_back(static_cast<double>(piml.electric_power_W(x)) * 1e-3);
      out.pbm_kW.push_back(s.pbm_p_em_W * 1e-3);
    }
    names += (names.empty() ? "" : ", ") + fs::path(logs[i]).filename().string();
  }
  out.source = names;
  return Status::kOk;
}

}  // namespace busrange::cli
