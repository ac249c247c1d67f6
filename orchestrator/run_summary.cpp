#include "orchestrator/run_summary.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "analysis/motion_analysis.hpp"
#include "orchestrator/atomic_file.hpp"
#include "orchestrator/outputs.hpp"
#include "protocol/transport.hpp"

namespace capsim::orch {
namespace fs = std::filesystem;

double steady_window(double t_end) { return std::max(1.0, 0.1 * t_end); }

void RunSummary::fail(const std::string& cause, int exit_code) {
  if (status_ == "failed") return;
  message_ = message_.empty() ? cause : message_ + "; " + cause;
  status_ = "failed";
  exit_code_ = exit_code;
}

void RunSummary::interrupt(const std::string& message) {
  status_ = "interrupted";
  message_ = message;
  exit_code_ = 130;
}

std::string RunSummary::write_running(const RunState& st, double wall_time) const {
  return write("running", st, wall_time);
}

void RunSummary::write_final(const RunState& st, double wall_time) {
  const std::string err = write(status_, st, wall_time);
  if (err.empty()) return;
  // Even the in-place rewrite failed (a full disk): the exit code and stderr carry the status.
  const std::string cause = "summary.json not written (" + err + ")";
  if (status_ == "failed")
    message_ += "; " + cause;
  else
    fail(cause, 2);
  spdlog::error("{}", cause);
}

std::string RunSummary::write(const std::string& status, const RunState& st, double wall_time) const {
  const std::string message = status == "running" ? "" : message_;
  std::ostringstream o;
  o.precision(17);
  o << "{\n  \"status\": \"" << json_escape(status) << "\",\n";
  o << "  \"nodes\": " << mesh_.nodes << ",\n  \"elements\": " << mesh_.elements << ",\n  \"dx\": " << mesh_.dx
    << ",\n";
  o << "  \"timing\": {\"fluid_compute_s\": " << timing.fluid_compute_s << ", \"fluid_call_s\": " << timing.fluid_call_s
    << ", \"wall_compute_s\": " << timing.wall_compute_s << ", \"wall_call_s\": " << timing.wall_call_s << "},\n";
  o << "  \"peak_memory_mb\": {\"capsim\": " << protocol::peak_rss_bytes() / 1048576.0
    << ", \"fluid\": " << timing.fluid_peak_mb << ", \"shell\": " << timing.wall_peak_mb << "},\n";
  o << "  \"message\": \"" << json_escape(message) << "\",\n";
  o << "  \"t\": " << st.t << ",\n  \"t_end\": " << t_end_ << ",\n  \"steps\": " << st.step << ",\n";
  o << "  \"dt\": " << st.dt << ",\n  \"wall_time_s\": " << wall_time << ",\n";
  o << "  \"fluid_evaluations\": " << st.fluid_evaluations << ",\n  \"wall_evaluations\": " << st.wall_evaluations
    << ",\n";
  o << "  \"rejected_steps\": " << st.rejected_steps << ",\n  \"server_restarts\": " << server_restarts << ",\n";
  o << "  \"steady_window\": " << steady_window(t_end_) << ",\n  \"steady\": {";
  std::string motion;  // the motion analysis' summary fields (analysis/motion_analysis.hpp)
  try {
    const Table t = read_csv((fs::path(dir_) / "timeseries.csv").string());
    const auto means = steady_means(t, steady_window(t_end_));
    bool first = true;
    for (const auto& c : t.columns) {
      if (!means.count(c)) continue;
      const double v = means.at(c);
      o << (first ? "\n" : ",\n") << "    \"" << json_escape(c) << "\": ";
      if (std::isfinite(v))
        o << v;
      else
        o << "null";
      first = false;
    }
    motion = analysis::motion_summary_fields(analysis::analyze_motion(analysis::motion_series(t.columns, t.rows)));
  } catch (const std::exception&) {
  }
  o << "\n  }" << (motion.empty() ? "" : ",\n  " + motion) << "\n}\n";
  return write_file_best_effort((fs::path(dir_) / "summary.json").string(), o.str());
}

void RunSummary::log_end(const RunState& st, double wall_time) const {
  if (timing.fluid_call_s > 0)
    spdlog::info(
        "time in calls: fluid {:.3f} s ({:.1f} % outside its compute: serialisation + transport), wall {:.3f} s "
        "({:.1f} %)",
        timing.fluid_call_s, 100 * (1 - timing.fluid_compute_s / timing.fluid_call_s), timing.wall_call_s,
        timing.wall_call_s > 0 ? 100 * (1 - timing.wall_compute_s / timing.wall_call_s) : 0.0);
  std::map<std::string, double> means;
  try {
    means = steady_means(read_csv((fs::path(dir_) / "timeseries.csv").string()), steady_window(t_end_));
  } catch (const std::exception&) {
  }
  spdlog::info("{} at t = {} after {} steps in {:.2f} s; steady Dxy = {:.6f}, theta = {:.3f} deg", status_, st.t,
               st.step, wall_time, means.count("Dxy") ? means.at("Dxy") : NAN,
               means.count("theta_deg") ? means.at("theta_deg") : NAN);
}

std::string mark_summary(const std::string& dir, const std::string& status, const std::string& message) {
  const std::string path = (fs::path(dir) / "summary.json").string();
  std::string text;
  try {
    text = read_file(path);
  } catch (const std::exception&) {
  }
  std::istringstream in(text);
  std::string line, out;
  bool has_status = false;
  while (std::getline(in, line)) {
    if (line.rfind("  \"status\": ", 0) == 0)
      line = "  \"status\": \"" + json_escape(status) + "\",", has_status = true;
    if (line.rfind("  \"message\": ", 0) == 0) line = "  \"message\": \"" + json_escape(message) + "\",";
    out += line + "\n";
  }
  if (!has_status)
    out = "{\n  \"status\": \"" + json_escape(status) + "\",\n  \"message\": \"" + json_escape(message) + "\"\n}\n";
  return write_file_best_effort(path, out);
}

}  // namespace capsim::orch
