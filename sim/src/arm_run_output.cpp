// `trackgrasp arm`'s files and console report (arm_run.hpp: write_arm_run, run_report).
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "plot_scripts.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {

using core::Vec3;

namespace {

using core::shortest_text;

void write_timeseries(const ArmRunResult& r, const std::filesystem::path& dir) {
  core::AtomicFile f(dir / "timeseries.csv");
  auto& os = f.stream();
  os << "t_s,state,train_x_m,train_y_m,train_z_m,capture_t_s,u0_px,v0_px,u1_px,v1_px,"
        "meas_x_m,meas_y_m,meas_z_m,truth_capture_x_m,truth_capture_y_m,truth_capture_z_m,"
        "est_x_m,est_y_m,est_z_m,est_vx_mps,est_vy_mps,est_vz_mps,"
        "host_pred_x_m,host_pred_y_m,host_pred_z_m,tg_pred_x_m,tg_pred_y_m,tg_pred_z_m,"
        "residual_m,cmd_x_m,cmd_y_m,cmd_z_m,tool_x_m,tool_y_m,tool_z_m,cross_mm,along_mm,"
        "vertical_mm,jaw_error_deg,jaw_opening_m,q1,q2,q3,q4,q5,q6,"
        "meas_step_m,est_step_m,true_step_m,cmd_jaw_error_deg,qc1,qc2,qc3,qc4,qc5,qc6,"
        "host_heading_error_deg,ray_gap_mm,host_dropped,bias_x_mm,bias_y_mm,bias_z_mm,"
        "host_pred_error_mm\n";
  const auto vec = [&](bool valid, const Vec3& v) {
    for (int i = 0; i < 3; ++i) os << ',' << (valid ? shortest_text(v[i]) : "");
  };
  const ArmRow* prev = nullptr;  // the previous row with a readout (for the steps)
  for (const ArmRow& row : r.rows) {
    const bool readout = row.capture_t_s >= 0.0;
    os << shortest_text(row.t_s) << ',' << row.state;
    vec(true, row.train_W);
    os << ',' << (readout ? shortest_text(row.capture_t_s) : "");
    for (const double uv : row.uv_px) os << ',' << (uv >= 0.0 ? shortest_text(uv) : "");
    vec(row.measured, row.measured_W);
    vec(readout, row.truth_at_capture_W);
    vec(row.estimate_valid, row.estimate_W);
    vec(row.estimate_valid, row.estimate_v_W);
    vec(row.sent, row.host_prediction_W);
    vec(true, row.predicted_W);
    os << ',' << shortest_text(row.residual_m);
    vec(true, row.commanded_tool_W);
    vec(true, row.actual_tool_W);
    for (const double v :
         {row.cross_mm, row.along_mm, row.vertical_mm, row.jaw_error_deg, row.jaw_opening_m})
      os << ',' << shortest_text(v);
    for (const double q : row.q_actual) os << ',' << shortest_text(q);
    // Fig. 13: the XY chord between consecutive measurements, the filter's speed × one cycle,
    // the true chord — all per vision cycle at the capture instant.
    const bool step = readout && prev != nullptr;
    os << ','
       << (step && row.measured && prev->measured
               ? shortest_text((row.measured_W - prev->measured_W).head<2>().norm())
               : "");
    os << ','
       << (row.estimate_valid ? shortest_text(row.estimate_v_W.head<2>().norm() *
                                              core::ticks_to_seconds(core::kTicksPerCycle))
                              : "");
    os << ','
       << (step
               ? shortest_text((row.truth_at_capture_W - prev->truth_at_capture_W).head<2>().norm())
               : "");
    os << ',' << shortest_text(row.cmd_jaw_error_deg);
    for (const double q : row.q_commanded) os << ',' << shortest_text(q);
    os << ',' << (row.sent ? shortest_text(row.host_heading_error_deg) : "");
    os << ',' << (row.ray_gap_m >= 0.0 ? shortest_text(1e3 * row.ray_gap_m) : "");
    os << ',' << row.host_dropped;
    vec(row.bias_valid, 1e3 * row.bias_W);
    os << ',' << (row.sent ? shortest_text(row.host_prediction_error_mm) : "");
    os << '\n';
    if (readout) prev = &row;
  }
  f.commit();
}

void write_transitions(const ArmRunResult& r, const std::filesystem::path& dir) {
  core::AtomicFile f(dir / "transitions.csv");
  f.stream() << "t_s,from,to,reason\n";
  for (const auto& tr : r.transitions)
    f.stream() << shortest_text(tr.t_s) << ',' << tr.from << ',' << tr.to << ",\"" << tr.reason
               << "\"\n";
  f.commit();
}

nlohmann::ordered_json summary_json(const ArmSummary& s) {
  nlohmann::ordered_json j;
  j["success"] = s.success;
  j["failure_reason"] = s.failure_reason;
  j["schema_done"] = s.schema_done;
  j["intercepted"] = s.intercepted;
  j["closed"] = s.closed;
  j["lifted"] = s.lifted;
  j["time_to_intercept_s"] = s.time_to_intercept_s;
  j["time_of_closure_s"] = s.time_of_closure_s;
  j["first_measurement_s"] = s.first_measurement_s;
  j["time_to_closure_s"] = s.time_to_closure_s;
  j["train_at_end"] = s.train_at_end;
  j["closure_cross_mm"] = s.closure_cross_mm;
  j["closure_along_mm"] = s.closure_along_mm;
  j["closure_vertical_mm"] = s.closure_vertical_mm;
  j["closure_jaw_error_deg"] = s.closure_jaw_error_deg;
  j["host_prediction_rms_mm"] = s.host_prediction_rms_mm;
  j["host_prediction_cross_rms_mm"] = s.host_prediction_cross_rms_mm;
  j["host_prediction_track_rms_mm"] = s.host_prediction_track_rms_mm;
  j["host_heading_rms_deg"] = s.host_heading_rms_deg;
  j["closure_3d_mm"] = s.closure_3d_mm;
  j["time_to_stable_tracking_s"] = s.time_to_intercept_s;
  j["track"] = {{"cross_rms_mm", s.track_cross_rms_mm}, {"cross_max_mm", s.track_cross_max_mm},
                {"along_rms_mm", s.track_along_rms_mm}, {"along_max_mm", s.track_along_max_mm},
                {"3d_rms_mm", s.track_3d_rms_mm},       {"3d_max_mm", s.track_3d_max_mm}};
  j["packets_lost"] = s.packets_lost;
  j["faults"] = {{"burst_dropped", s.burst_dropped},
                 {"burst_corrupted", s.burst_corrupted},
                 {"outliers", s.outliers},
                 {"frames_dropped", s.frames_dropped},
                 {"distractor_cycles", s.distractor_cycles}};
  j["oracles"] = s.oracles;
  if (s.host_calibration) {
    const HostCalibration& h = *s.host_calibration;
    const RigError& e = h.error;
    j["host_calibration"] = {{"views_used", h.views_used},
                             {"rms_px", h.rms_px},
                             {"stereo_rms_px", h.stereo_rms_px},
                             {"error_against_truth",
                              {{"camera_centre_mm", e.centre_mm},
                               {"camera_rotation_deg", e.rotation_deg},
                               {"focal_percent", e.focal_percent},
                               {"track_rms_mm", e.track_rms_mm},
                               {"track_max_mm", e.track_max_mm}}}};
  }
  j["host"] = {{"measurements_gated", s.measurements_gated},
               {"ray_gap_rejected", s.ray_gap_rejected},
               {"arm_coasted", s.arm_coasted},
               {"bias_corrected", s.bias_corrected},
               {"packets_below_table", s.packets_below_table},
               {"reacquisitions", s.reacquisitions}};
  j["packets"] = {{"sent", s.packets_sent},           {"dropped", s.packets_dropped},
                  {"corrupted", s.packets_corrupted}, {"accepted", s.packets_accepted},
                  {"rejected", s.packets_rejected},   {"in_flight_at_end", s.packets_in_flight}};
  j["safety"] = {{"servo_steps_checked", s.safety.steps_checked},
                 {"violations", s.safety.violations()},
                 {"joint_limit", s.safety.joint_limit},
                 {"speed_limit", s.safety.speed_limit},
                 {"accel_limit", s.safety.accel_limit},
                 {"tool_below_table", s.safety.tool_below_table},
                 {"outside_workspace", s.safety.outside_workspace},
                 {"first", s.safety.first}};
  j["ik_failures"] = s.ik_failures;
  j["ik_branch_refusals"] = s.ik_branch_refusals;
  j["floor_clamps"] = s.floor_clamps;
  j["workspace_clamps"] = s.workspace_clamps;
  j["shaped_workspace_clamps"] = s.shaped_workspace_clamps;
  j["joint_scaled_steps"] = s.joint_scaled_steps;
  j["joint_braked_steps"] = s.joint_braked_steps;
  j["q6_half_turns"] = {{"at_limit", s.q6_limit_half_turns},
                        {"requested", s.q6_requested_half_turns},
                        {"held_at_limit_periods", s.q6_limit_holds},
                        {"intercepts_refused", s.intercepts_refused}};
  j["servo_clipped_commands"] = s.servo_clipped;
  j["rate_limited_commands"] = s.rate_limited;
  return j;
}

}  // namespace

namespace {

// One TUM line: t x y z qx qy qz qw (17 significant digits; evo's and the TUM benchmark's format).
void tum_line(std::ostream& os, double t, const core::Vec3& p, const Eigen::Quaterniond& q) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, p.x(),
                p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  os << buf;
}

void write_tum(const ArmRunResult& r, const std::filesystem::path& dir) {
  core::AtomicFile truth(dir / "tum_truth.txt"), pred(dir / "tum_host_prediction.txt"),
      tool(dir / "tum_tool.txt");
  for (core::AtomicFile* f : {&truth, &pred, &tool})
    f->stream() << "# timestamp tx ty tz qx qy qz qw (s; m in W; trackgrasp sim)\n";
  double last_pred_t = -1.0;
  for (const ArmRow& row : r.rows) {
    tum_line(truth.stream(), row.t_s, row.train_W, row.train_q_W);
    tum_line(tool.stream(), row.t_s, row.actual_tool_W, row.actual_tool_q_W);
    if (row.sent && row.host_prediction_t_s > last_pred_t) {  // stamps strictly increasing
      const Eigen::Quaterniond q(
          Eigen::AngleAxisd(row.host_prediction_heading_rad, core::Vec3::UnitZ()));
      tum_line(pred.stream(), row.host_prediction_t_s, row.host_prediction_W, q);
      last_pred_t = row.host_prediction_t_s;
    }
  }
  for (core::AtomicFile* f : {&truth, &pred, &tool}) f->commit();
}

/// The row of the vision cycle at or just after t_s (the last row when t_s is past the end).
const ArmRow& row_at(const ArmRunResult& r, double t_s) {
  const auto it = std::lower_bound(r.rows.begin(), r.rows.end(), t_s,
                                   [](const ArmRow& row, double t) { return row.t_s < t; });
  return it == r.rows.end() ? r.rows.back() : *it;
}

/// run_marks.gp: the run's schema states and events as gnuplot variables, loaded by
/// setpoints_xyz.gp (states shaded, closure marked) and track_xy.gp (start and grasp marked).
///   state_t0[i], state_t1[i] (s), state_name[i]: the i-th stretch of one schema state;
///   closure_t (s; NaN: the jaws never closed); start_x, start_y (m, W: the train at t = 0);
///   tool0_x, tool0_y (the tool at t = 0); grasp_x, grasp_y (the tool at closure; NaN: none).
void write_run_marks(const ArmRunResult& r, const std::filesystem::path& dir) {
  core::AtomicFile f(dir / "run_marks.gp");
  auto& os = f.stream();
  os << "# The run's schema states and events (trackgrasp sim), loaded by setpoints_xyz.gp and\n"
        "# track_xy.gp.\n";
  std::vector<std::size_t> starts;  // the first row of every stretch of one state
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    if (i == 0 || r.rows[i].state != r.rows[i - 1].state) starts.push_back(i);
  const auto list = [&](const char* name, auto value) {
    os << "array " << name << '[' << starts.size() << "] = [";
    for (std::size_t k = 0; k < starts.size(); ++k) os << (k ? ", " : "") << value(k);
    os << "]\n";
  };
  if (!starts.empty()) {
    list("state_t0", [&](std::size_t k) { return shortest_text(r.rows[starts[k]].t_s); });
    list("state_t1", [&](std::size_t k) {
      return shortest_text(k + 1 < starts.size() ? r.rows[starts[k + 1]].t_s : r.rows.back().t_s);
    });
    list("state_name", [&](std::size_t k) { return '"' + r.rows[starts[k]].state + '"'; });
  }
  const auto xy = [&](const char* name, bool valid, const Vec3& p) {
    os << name << "_x = " << (valid ? shortest_text(p.x()) : "NaN") << "; " << name
       << "_y = " << (valid ? shortest_text(p.y()) : "NaN") << '\n';
  };
  const bool closed = r.summary.closed && !r.rows.empty();
  os << "closure_t = " << (closed ? shortest_text(r.summary.time_of_closure_s) : "NaN") << '\n';
  xy("start", !r.rows.empty(), r.rows.empty() ? Vec3::Zero() : r.rows.front().train_W);
  xy("tool0", !r.rows.empty(), r.rows.empty() ? Vec3::Zero() : r.rows.front().actual_tool_W);
  xy("grasp", closed, closed ? row_at(r, r.summary.time_of_closure_s).actual_tool_W : Vec3::Zero());
  f.commit();
}

}  // namespace

std::vector<std::filesystem::path> write_arm_run(const ArmRunResult& r,
                                                 const std::filesystem::path& dir,
                                                 const RunProvenance* provenance) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw core::Error(dir.string(), "--out", "a directory that can be created");
  write_timeseries(r, dir);
  write_transitions(r, dir);
  write_tum(r, dir);
  write_run_marks(r, dir);
  {
    core::AtomicFile f(dir / "summary.json");
    nlohmann::ordered_json j = summary_json(r.summary);
    if (provenance)
      j["provenance"] = {{"version", provenance->version},
                         {"commit", provenance->commit},
                         {"scenario_sha256", provenance->scenario_sha256},
                         {"overrides", provenance->overrides}};
    f.stream() << j.dump(2) << '\n';
    f.commit();
  }
  std::vector<std::filesystem::path> pngs;
  const std::pair<const char*, const char*> plots[] = {{"loop_arc_length", "arc_length.png"},
                                                       {"setpoints_xyz", "setpoints_xyz.png"},
                                                       {"track_xy", "track_xy.png"}};
  for (const auto& [script, name] : plots) {
    const std::filesystem::path png = dir / name;
    if (detail::run_plot(script, dir, "datafile='timeseries.csv'", png)) pngs.push_back(png);
  }
  return pngs;
}

std::string run_report(const ArmRunResult& r, double duration_s) {
  const ArmSummary& s = r.summary;
  std::string o;
  char line[512];
  const auto add = [&](auto... args) {
    std::snprintf(line, sizeof line, args...);
    o += line;
  };
  add("%.1f s simulated (%.0fx real time), %zu vision cycles, %zu transitions\n", duration_s,
      s.sim_over_wall, r.rows.size(), r.transitions.size());
  for (const auto& tr : r.transitions)
    add("  %7.3f s  %-9s -> %-9s  %s\n", tr.t_s, tr.from.c_str(), tr.to.c_str(), tr.reason.c_str());
  add("host predictions (capture + horizon): RMS %.2f mm, cross-track %.2f mm\n",
      s.host_prediction_rms_mm, s.host_prediction_cross_rms_mm);
  add("TRACK: cross-track RMS %.2f mm (max %.2f), along-track RMS %.2f mm, 3-D RMS %.2f mm\n",
      s.track_cross_rms_mm, s.track_cross_max_mm, s.track_along_rms_mm, s.track_3d_rms_mm);
  if (s.closed)
    add("closure at %.3f s: cross %.2f mm, along %.2f mm, vertical %.2f mm, jaws %.2f deg\n",
        s.time_of_closure_s, s.closure_cross_mm, s.closure_along_mm, s.closure_vertical_mm,
        s.closure_jaw_error_deg);
  add("%s%s\n", s.success ? "SUCCESS: grasped and lifted" : "FAILURE: ",
      s.success ? "" : s.failure_reason.c_str());
  add("%s; packets sent %llu, dropped %llu, corrupted %llu, rejected %llu\n",
      s.schema_done ? "schema done" : (s.closed ? "jaws closed" : "no closure"),
      static_cast<unsigned long long>(s.packets_sent),
      static_cast<unsigned long long>(s.packets_dropped),
      static_cast<unsigned long long>(s.packets_corrupted),
      static_cast<unsigned long long>(s.packets_rejected));
  return o;
}

}  // namespace trackgrasp::sim
