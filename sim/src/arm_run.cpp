// `trackgrasp arm` (arm_run.hpp): the scheduler over the loop's blocks (arm_loop.hpp).
#include "trackgrasp/sim/arm_run.hpp"

#include <chrono>
#include <cmath>

#include "arm_loop.hpp"
#include "arm_start.hpp"
#include "loop_view.hpp"
#include "run_recording.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {

using core::Ticks;

bool TimeWindow::contains(Ticks t) const {
  const Ticks a = core::seconds_to_ticks(start_s);
  return t >= a && t < a + core::seconds_to_ticks(duration_s);
}

bool FaultParams::any() const {
  return outlier_probability > 0 || frame_drop_probability > 0 || distractor_weight > 0 ||
         !link_bursts.empty() || !stalls.empty();
}

void ArmRunConfig::validate() const {
  control.validate();
  if (!(duration_s > 0.0 && duration_s <= 3600.0))
    throw core::Error("arm", "duration_s", "a duration in (0, 3600] s");
  if (record_images_every < 1 || record_images_every > 3600)
    throw core::Error("arm", "record_images_every", "an integer in [1, 3600] vision cycles");
  if (latency_cycles < 0 || latency_cycles > 600)
    throw core::Error("arm", "latency_cycles", "0 to 600 vision cycles");
  if (!(host_noise_m >= 0.0 && host_noise_m <= 0.1))
    throw core::Error("arm", "host_noise_m", "a noise σ in [0, 0.1] m");
  if (!(gate_m >= 0.0 && gate_m <= 10.0))
    throw core::Error("arm", "gate_m", "a gate in [0, 10] m (0: none)");
  if (bias_synthesis && bias_model)
    throw core::Error("arm", "bias_model", "not with oracle.bias_synthesis (one bias calibration)");
  if (warmup_measurements < 1 || warmup_measurements > 6000)
    throw core::Error("arm", "warmup_measurements", "an integer in [1, 6000]");
  if (!(arm_coast_m >= 0.0 && arm_coast_m <= 10.0))
    throw core::Error("arm", "arm_coast_m", "a distance in [0, 10] m (0: none)");
  if (start_tool_W && !start_tool_W->allFinite())
    throw core::Error("arm", "start_tool_W", "a finite point [x, y, z] in W");
  if (!(pixel_noise_px >= 0.0 && pixel_noise_px <= 50.0))
    throw core::Error("arm", "pixel_noise_px", "a noise σ in [0, 50] px");
  tracking::make_filter(filter, filter_params);  // throws for an unknown filter or parameter
  const auto window = [](const TimeWindow& w, const std::string& key) {
    if (!(std::isfinite(w.start_s) && w.start_s >= 0.0))
      throw core::Error("arm", key + ".start_s", "a start time ≥ 0 s");
    if (!(w.duration_s > 0.0 && w.duration_s <= 3600.0))
      throw core::Error("arm", key + ".duration_s", "a duration in (0, 3600] s");
  };
  const auto fraction = [](double v, const std::string& key) {
    if (!(v >= 0.0 && v <= 1.0)) throw core::Error("arm", key, "a probability in [0, 1]");
  };
  fraction(faults.outlier_probability, "faults.outlier_probability");
  fraction(faults.frame_drop_probability, "faults.frame_drop_probability");
  fraction(faults.distractor_weight, "faults.distractor.weight");
  if (faults.distractor_weight > 0.0) window(faults.distractor, "faults.distractor");
  if (!(faults.distractor_radius_m > 0.0 && faults.distractor_radius_m < 10.0))
    throw core::Error("arm", "faults.distractor.radius_m", "a radius in (0, 10) m");
  if (!(std::isfinite(faults.distractor_speed_mps) && std::abs(faults.distractor_speed_mps) < 10))
    throw core::Error("arm", "faults.distractor.speed_mps", "a speed below 10 m/s");
  for (std::size_t i = 0; i < faults.link_bursts.size(); ++i) {
    const LinkBurst& b = faults.link_bursts[i];
    const std::string key = "faults.link_bursts[" + std::to_string(i) + "]";
    window({b.start_s, b.duration_s}, key);
    fraction(b.drop_probability, key + ".drop_probability");
    fraction(b.corrupt_probability, key + ".corrupt_probability");
    if (!(b.extra_latency_s >= 0.0 && b.extra_latency_s <= 10.0))
      throw core::Error("arm", key + ".extra_latency_s", "a delay in [0, 10] s");
  }
  for (std::size_t i = 0; i < faults.stalls.size(); ++i)
    window(faults.stalls[i], "faults.stalls[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < dropouts.size(); ++i) {
    const Dropout& d = dropouts[i];
    const std::string key = "dropouts[" + std::to_string(i) + "]";
    if (!(std::isfinite(d.start_s) && d.start_s >= 0.0))
      throw core::Error("arm", key + ".start_s", "a start time ≥ 0 s");
    if (!(d.duration_s > 0.0 && d.duration_s <= 3600.0))
      throw core::Error("arm", key + ".duration_s", "a duration in (0, 3600] s");
    if (d.camera < -1 || d.camera > 1)
      throw core::Error("arm", key + ".camera", "0, 1 or both (−1)");
  }
}

namespace {

/// What a vision cycle hands the host and the view: the world now, the arm at the servos' q
/// where something draws it (the render mode, a video or a window), else the tool alone (the
/// host's arm-proximity coast needs nothing more).
world::WorldState world_for_vision(const ArmRunConfig& c, const world::Track& track, Ticks t,
                                   const detail::PlantBlock& plant, const core::Pose& X_WT,
                                   const core::Pose& X_WTrain, bool draw_arm) {
  world::WorldState now;
  if (draw_arm) {
    const world::ArmState arm = world::arm_state_from_links(
        c.world.X_WS, control::puma560_link_poses(plant.servo.q()), c.world.gripper_length_m,
        plant.servo.q(), plant.gripper.opening_m());
    return world::world_state_at(c.world, track, t, arm);
  }
  now.train.track_point = {core::Vec3::Zero(), 0.0, 0.0};  // not read: defined for the copy
  now.train.X_WTrain = X_WTrain;
  now.arm.X_WT = X_WT;
  return now;
}

/// One vision cycle in the --video / --view window: the render mode's own frames, else the
/// view renders them.
void show(detail::LoopView& view, Ticks t, const world::WorldState& now,
          const detail::HostBlock& host, const ArmRow& row) {
  std::array<core::ConstImageView<std::uint8_t>, 2> frames;
  const detail::CameraVision* cams = host.cameras();
  const RenderCentroidSource* src = cams ? cams->render_source() : nullptr;
  if (src) frames = {src->frame(0), src->frame(1)};
  view.cycle(t, now, host.host() ? &host.host()->last() : nullptr, row.state, row.commanded_tool_W,
             src ? &frames : nullptr);
}

std::vector<std::string> oracles_on(const ArmRunConfig& c) {
  std::vector<std::string> on;
  if (c.vision == HostVision::kPerfect) return {"perfect_vision"};
  if (c.uses_true_rig()) on.emplace_back("true_rig");
  if (c.vision == HostVision::kRender && c.render_vision.ego_render) on.emplace_back("ego_render");
  if (c.vision == HostVision::kRender && c.bias_synthesis) on.emplace_back("bias_synthesis");
  return on;
}

void finish_summary(ArmSummary& sum, bool held, std::optional<Ticks> first_measurement) {
  sum.success = sum.failure_reason.empty() && held && sum.lifted;
  if (sum.failure_reason.empty() && !sum.success)
    sum.failure_reason = sum.train_at_end && !sum.closed ? "the train reached the end of its path"
                         : !sum.intercepted              ? "tracking never became stable"
                         : !sum.closed                   ? "the jaws never closed"
                                                         : "not lifted 0.05 m before the run ended";
  if (first_measurement) sum.first_measurement_s = core::ticks_to_seconds(*first_measurement);
  if (sum.closed && first_measurement)
    sum.time_to_closure_s = sum.time_of_closure_s - sum.first_measurement_s;
}

/// The host's cycle ran the cameras (and the bias lap): its own share is what is left.
void split_host_time(const detail::HostBlock& host, LoopTimes& times) {
  if (const detail::CameraVision* v = host.cameras()) {
    times.vision_s = v->seconds();
    if (const RenderCentroidSource* src = v->render_source()) times.render = src->times();
  }
  times.bias_lap_s = host.bias_lap_seconds();
  times.host_s -= times.vision_s + times.bias_lap_s;
}

}  // namespace

/// The scheduler: one integer clock, the blocks stepped at their rates in arm_loop.hpp's order.
ArmRunResult run_arm(const ArmRunConfig& c) {
  c.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const world::Track track(c.world.track);
  detail::check_track_in_reach(c, track);
  const control::TransformEquation eq =
      control::TransformEquation::with_gripper(c.world.X_WS, c.world.gripper_length_m);
  const detail::StartPose start = detail::choose_start_pose(c, track, eq);
  control::SerialLinkParams link_params = c.control.link;
  link_params.seed = detail::mix_seed(link_params.seed, c.seed);
  control::SharedLink link(link_params);
  detail::TrajectoryBlock trajectory(c, eq, start, link);
  detail::PlantBlock plant(c, eq, start);
  detail::LineBlock line(c, link);
  detail::HostBlock host(c, track);
  const core::StereoRig cameras = detail::true_rig_of(c);  // the views draw what they see
  std::optional<detail::LoopView> view;                    // (it holds the rig)
  const bool recording = !c.record_path.empty();
  if (!c.video_path.empty() || c.view || !c.snapshot_dir.empty() || recording)
    view.emplace(c, track, cameras);  // the recording's images are the view's
  std::optional<detail::RunRecorder> recorder;
  if (recording) recorder.emplace(c, track, cameras);
  const bool draw_arm = view.has_value() || c.vision == HostVision::kRender;
  ArmRunResult out;
  detail::ContactObserver contact(c, out.summary);
  detail::TransitionObserver transitions;
  detail::MetricsObserver metrics(c, track);
  Ticks end = core::seconds_to_ticks(c.duration_s);
  out.rows.reserve(static_cast<std::size_t>(end / core::kTicksPerCycle) + 1);
  std::uint16_t seq = 0;
  LoopTimes& times = out.times;  // wall clock only: nothing below reads it
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  times.setup_s = since(wall0);
  for (Ticks next_vision = 0;;) {
    const Ticks t = std::min(next_vision, trajectory.next_period());
    if (t > end) break;
    const bool vision_tick = t == next_vision;
    auto t_arm = Clock::now();
    plant.advance_to(t);
    times.arm_s += since(t_arm);
    const core::Pose X_WT = plant.tool_pose();
    const world::TrainState train = world::world_state_at(c.world, track, t, {}).train;
    const core::Pose& X_WTrain = train.X_WTrain;
    if (train.at_end && !out.summary.train_at_end) {  // an open path's end: the run ends here
      out.summary.train_at_end = true;
      end = t;
    }
    world::WorldState now;
    std::optional<detail::MetricsObserver::PacketError> packet_error;  // for the row
    if (vision_tick) {
      next_vision += core::kTicksPerCycle;
      now = world_for_vision(c, track, t, plant, X_WT, X_WTrain, draw_arm);
      const auto t_host = Clock::now();
      const std::optional<control::SetpointPacket> packet =
          host.cycle(t, now, plant.servo.q(), seq);
      times.host_s += since(t_host);
      ++times.vision_cycles;
      if (packet) {
        line.send(t, *packet);
        ++seq;
        packet_error = metrics.on_packet(*packet);
      }
    }
    t_arm = Clock::now();
    line.release_due(t);
    trajectory.poll(t);
    if (t == trajectory.next_period()) trajectory.step(t, X_WT, plant);
    plant.gripper.advance_to(t);
    times.arm_s += since(t_arm);
    const detail::ToolError e = detail::tool_error(X_WT, X_WTrain, c.control.grasp.grasp_height_m);
    contact.observe(t, X_WT, X_WTrain, plant.gripper, e);
    const control::GraspSchemaOutput& so = trajectory.planner().last();
    transitions.observe(trajectory.planner().schema(), out);
    if (!vision_tick) continue;
    ArmRow row = detail::make_row(
        c, track, {t, &so, &trajectory.command(), &plant, &host, X_WT, X_WTrain, e, packet_error});
    metrics.on_row(so.state, so.stable_count, e, out.summary);
    if (view) show(*view, t, now, host, row);
    if (recorder) recorder->cycle(t, now, row, out.transitions, view->frames());
    out.rows.push_back(std::move(row));
  }
  if (view) view->finish();
  if (recorder) recorder->finish(out.transitions);
  out.summary.oracles = oracles_on(c);
  out.summary.host_calibration = host.calibration();
  finish_summary(out.summary, contact.held(), host.first_measurement());
  metrics.finish(out.summary);
  detail::collect_counters(host, line, link, trajectory, plant, out.summary);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.summary.sim_over_wall = wall > 0.0 ? c.duration_s / wall : 0.0;
  times.total_s = wall;
  split_host_time(host, times);
  return out;
}

}  // namespace trackgrasp::sim
