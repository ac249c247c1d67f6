#include "orchestrator/outputs/run_summary.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "analysis/motion_analysis.hpp"
#include "analysis/motion_outlook.hpp"
#include "analysis/relaxation.hpp"
#include "common/peak_memory.hpp"
#include "orchestrator/outputs/atomic_file.hpp"
#include "orchestrator/outputs/compression_report.hpp"
#include "orchestrator/outputs/outputs.hpp"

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

Status RunSummary::write_running(const RunState& st, double wall_time) const { return write("running", st, wall_time); }

void RunSummary::write_final(const RunState& st, double wall_time) {
  const Status written = write(status_, st, wall_time);
  if (written.ok()) return;
  // Even the in-place rewrite failed (a full disk): the exit code and stderr carry the status.
  const std::string cause = "summary.json not written (" + written.message() + ")";
  if (status_ == "failed")
    message_ += "; " + cause;
  else
    fail(cause, 2);
  spdlog::error("{}", cause);
}

namespace {
/// summary.json's text: two-space indents; bytes that are not UTF-8 (a server's message) are
/// replaced, never a reason to lose the summary.
std::string summary_text(const nlohmann::ordered_json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}
}  // namespace

Status RunSummary::write(const std::string& status, const RunState& st, double wall_time) const {
  using Json = nlohmann::ordered_json;
  Json j = {{"status", status}, {"nodes", mesh_.nodes}, {"elements", mesh_.elements}, {"dx", mesh_.dx}};
  j["timing"] = {{"fluid_compute_s", timing.fluid_compute_s},
                 {"fluid_call_s", timing.fluid_call_s},
                 {"wall_compute_s", timing.wall_compute_s},
                 {"wall_call_s", timing.wall_call_s}};
  j["peak_memory_mb"] = {{"capsim", common::peak_rss_bytes() / 1048576.0},
                         {"fluid", timing.fluid_peak_mb},
                         {"shell", timing.wall_peak_mb}};
  j["message"] = status == "running" ? "" : message_;
  j["t"] = st.t;
  j["t_end"] = t_end_;
  j["steps"] = st.step;
  j["dt"] = st.dt;
  j["wall_time_s"] = wall_time;
  j["fluid_evaluations"] = st.fluid_evaluations;
  j["wall_evaluations"] = st.wall_evaluations;
  j["rejected_steps"] = st.rejected_steps;
  j["jacobian_rebuilds"] = st.jacobian_rebuilds;    // time.integrator = "ros2" (0 otherwise)
  j["jacobian_refactors"] = st.jacobian_refactors;  // factorisations of a kept Jacobian for a new step
  j["server_restarts"] = server_restarts;
  j["steady_window"] = steady_window(t_end_);
  j["steady"] = Json::object();  // non-finite means are written as null
  try {
    const Table t = read_csv((fs::path(dir_) / "timeseries.csv").string());
    const auto means = steady_means(t, steady_window(t_end_));
    for (const auto& c : t.columns)  // a mean of t or of the step count means nothing
      if (means.count(c) && c != "t" && c != "step") j["steady"][c] = means.at(c);
    if (plain_membrane)
      if (const auto c = compression_report(t, steady_window(t_end_))) j["compressed"] = compression_json(*c);
    // The regime the last line reports (relaxation.hpp: "relaxing" or "at rest" after flow.stop_at).
    j.update(analysis::motion_summary(
        analysis::analyze_run_motion(analysis::motion_series(t.columns, t.rows), flow_stop_at)));
  } catch (const std::exception& e) {  // the rows unreadable: the summary still carries the status, and why
    j["steady_error"] = e.what();
    spdlog::warn("summary.json: no steady means or motion analysis: {}", e.what());
  }
  return write_file_best_effort((fs::path(dir_) / "summary.json").string(), summary_text(j));
}

void RunSummary::log_end(const RunState& st, double wall_time) const {
  if (timing.fluid_call_s > 0)
    spdlog::info(
        "time in calls: fluid {:.3f} s ({:.1f} % outside its compute: serialisation + transport), wall {:.3f} s "
        "({:.1f} %)",
        timing.fluid_call_s, 100 * (1 - timing.fluid_compute_s / timing.fluid_call_s), timing.wall_call_s,
        timing.wall_call_s > 0 ? 100 * (1 - timing.wall_compute_s / timing.wall_call_s) : 0.0);
  spdlog::info("{}", last_line(st, wall_time));
}

namespace {
std::string format(const char* fmt, auto... args) {
  char b[512];
  std::snprintf(b, sizeof(b), fmt, args...);
  return b;
}

double column_at(const Table& t, const std::string& name, size_t row) {
  const size_t c = t.col(name);
  return row < t.rows.size() && c < t.rows[row].size() ? t.rows[row][c] : NAN;
}

/// What the capsule did, from timeseries.csv (the part of the last line after the status).
std::string capsule_report(const Table& t, double t_end, double stop_at) {
  if (t.rows.size() < 2) return "fewer than two rows: nothing to report";
  if (stop_at > 0)  // after flow.stop_at: the regime summary.json carries too (relaxation.hpp)
    if (const auto relaxation = analysis::relaxation_after(analysis::motion_series(t.columns, t.rows), stop_at))
      return relaxation->regime + " " + relaxation->reason();
  if (column_at(t, "D13", 0) <= analysis::MotionCriteria{}.sphere_D) {  // a sphere: Dxy is the measure (seed §4.2)
    const auto means = steady_means(t, steady_window(t_end));
    return format("steady Dxy = %.6f, theta = %.3f deg (means over the last %g)",
                  means.count("Dxy") ? means.at("Dxy") : NAN, means.count("theta_deg") ? means.at("theta_deg") : NAN,
                  steady_window(t_end));
  }
  const analysis::MotionAnalysis a = analysis::analyze_motion(analysis::motion_series(t.columns, t.rows));
  if (a.regime == "unsettled")
    return "unsettled (" + a.reason + "); " + analysis::outlook_text(analysis::motion_outlook(a));
  const auto eq = [&](const char* q) { return a.equilibrium.count(q) ? a.equilibrium.at(q) : NAN; };
  return format(
      "%s, T = %.4g; over W = [%.4g, %.4g]: zeta = %.2f deg (max %.2f), xi = %.2f deg, D12 = %.4f, "
      "energy = %.4g",
      a.regime.c_str(), a.period, a.window_start, a.window_end, a.zeta_mean_deg, a.zeta_max_deg, a.xi_mean_deg,
      eq("D12"), a.energy_mean);
}
}  // namespace

std::string RunSummary::last_line(const RunState& st, double wall_time) const {
  std::string line =
      format("%s at t = %g after %ld steps in %.2f s; ", status_.c_str(), st.t, long(st.step), wall_time);
  try {
    const Table t = read_csv((fs::path(dir_) / "timeseries.csv").string());
    line += capsule_report(t, t_end_, flow_stop_at);
    if (plain_membrane)  // the remedies, where the membrane's answer was computed under compression
      if (const auto c = compression_report(t, steady_window(t_end_)); c && c->compressed())
        line += "; warning: " + compression_warning(*c);
  } catch (const std::exception& e) {
    line += std::string("no report (") + e.what() + ")";
  }
  return line;
}

Status mark_summary(const std::string& dir, const std::string& status, const std::string& message) {
  const std::string path = (fs::path(dir) / "summary.json").string();
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(read_file(path));
  } catch (const std::exception&) {  // absent or unreadable: the two fields alone
  }
  if (!j.is_object() || !j.contains("status")) j = {{"status", ""}, {"message", ""}};
  j["status"] = status;
  j["message"] = message;
  return write_file_best_effort(path, summary_text(j));
}

}  // namespace capsim::orch
