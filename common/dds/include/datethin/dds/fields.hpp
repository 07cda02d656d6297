#pragma once
// The field list of every generated struct, in IDL order, written once. JSON conversion and the
// generic sample checks (non-finite numbers, string bounds) walk these lists, so adding a field
// to the IDL means adding it here and nowhere else. Enum names are listed here too.

#include "datethin.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace datethin::dds {

// ---- Enum names (IDL order) --------------------------------------------------------------
template <class E>
struct EnumNames;

#define DATETHIN_ENUM(Type, ...)                    \
  template <>                                       \
  struct EnumNames<datethin_##Type> {               \
    static constexpr std::array names{__VA_ARGS__}; \
  };

DATETHIN_ENUM(TaskKind, "TASK_THINNING", "TASK_THROWING")
DATETHIN_ENUM(Whorl, "WHORL_UNKNOWN", "WHORL_1", "WHORL_2", "WHORL_3")
DATETHIN_ENUM(Epoch, "EPOCH_UNKNOWN", "EPOCH_1", "EPOCH_2", "EPOCH_3")
DATETHIN_ENUM(Stage, "STAGE_UNKNOWN", "STAGE_GENERATOR", "STAGE_FUSION", "STAGE_MAPPER",
              "STAGE_PLANNER", "STAGE_ARM", "STAGE_RECORDER", "STAGE_OPERATOR")
DATETHIN_ENUM(TaskStatus, "STATUS_DONE", "STATUS_REJECTED", "STATUS_FAILED", "STATUS_CANCELLED",
              "STATUS_TIMED_OUT")
DATETHIN_ENUM(ImageEncoding, "ENCODING_BGR8", "ENCODING_MONO8", "ENCODING_PNG", "ENCODING_JPEG")
DATETHIN_ENUM(FlightModel, "FLIGHT_BALLISTIC", "FLIGHT_ADAPTED")
DATETHIN_ENUM(ArmMode, "ARM_IDLE", "ARM_MOVING", "ARM_HOLDING", "ARM_EMERGENCY_STOPPED",
              "ARM_FAULT")
DATETHIN_ENUM(SafetyCommand, "SAFETY_HOLD", "SAFETY_RESUME", "SAFETY_EMERGENCY_STOP")
DATETHIN_ENUM(ServiceState, "SERVICE_STARTING", "SERVICE_RUNNING", "SERVICE_DEGRADED",
              "SERVICE_STOPPING", "SERVICE_FAILED")
#undef DATETHIN_ENUM

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::names;
};

// Reads the raw 32-bit value: an out-of-range enum (bad input from the wire or a probe) must not
// be loaded as the enum type, which is undefined behaviour.
template <NamedEnum E>
std::uint32_t enum_raw(const E& value) {
  static_assert(sizeof(E) == sizeof(std::uint32_t), "IDL enums are 32 bits");
  std::uint32_t raw = 0;
  std::memcpy(&raw, &value, sizeof raw);
  return raw;
}

// Whether the raw value names one of the enum's values.
template <NamedEnum E>
bool enum_in_range(const E& value) {
  return enum_raw(value) < EnumNames<E>::names.size();
}

template <NamedEnum E>
std::string_view enum_name(const E& value) {
  const auto i = static_cast<std::size_t>(enum_raw(value));
  return i < EnumNames<E>::names.size() ? std::string_view(EnumNames<E>::names[i])
                                        : std::string_view("?");
}

// ---- Field lists ---------------------------------------------------------------------------
// visit_fields(v, s) calls v("name", s.name) for each field; S may be const.
#define DATETHIN_FIELDS(Type, ...)                                                                 \
  template <class V, class S>                                                                      \
  requires std::is_same_v<std::remove_const_t<S>, datethin_##Type> void visit_fields(V& v, S& s) { \
    __VA_ARGS__                                                                                    \
  }
#define F(name) v(#name, s.name);

DATETHIN_FIELDS(Header,
                F(producer) F(instance) F(sequence_number) F(source_time_ns) F(wall_time_ns))
DATETHIN_FIELDS(Vector3, F(x) F(y) F(z))
DATETHIN_FIELDS(Quaternion, F(w) F(x) F(y) F(z))
DATETHIN_FIELDS(Pose, F(position_m) F(orientation))
DATETHIN_FIELDS(PixelPoint, F(u_px) F(v_px))
DATETHIN_FIELDS(CameraIntrinsics, F(fx_px) F(fy_px) F(cx_px) F(cy_px) F(distortion))
DATETHIN_FIELDS(CaptureContext, F(whorl) F(epoch) F(tree_label) F(row_label))
DATETHIN_FIELDS(CameraFrame,
                F(header) F(camera_id) F(frame_sequence) F(bunch_id) F(context) F(width_px)
                    F(height_px) F(encoding) F(intrinsics) F(camera_pose) F(pixels))
DATETHIN_FIELDS(SonarReading,
                F(header) F(sensor_id) F(bunch_id) F(frame_sequence) F(range_m)
                    F(fruitlet_load_estimate) F(fruitlet_load_error_fraction) F(sensor_pose))
DATETHIN_FIELDS(Fruitlet, F(center_m) F(radius_m))
DATETHIN_FIELDS(Spikelet, F(cluster) F(bezier_control_points_m) F(length_m) F(fruitlets))
DATETHIN_FIELDS(BunchSway,
                F(pivot_m) F(axis) F(amplitude_deg) F(period_s) F(phase_rad) F(start_time_ns))
DATETHIN_FIELDS(BunchTruth,
                F(header) F(bunch_id) F(seed) F(whorl) F(epoch) F(drawn_parameters) F(fruitlet_load)
                    F(remaining_length_cm) F(target_fruitlets_per_spikelet) F(target_fruits_left)
                        F(bundling_point_m) F(bunch_pose) F(sway) F(spikelets))
DATETHIN_FIELDS(TaskParameters,
                F(header) F(task_id) F(revision) F(kind) F(bunch_id) F(whorl) F(epoch)
                    F(fruitlet_load) F(spikelet_length_cm) F(spikelet_width_cm)
                        F(spikelet_angle_deg) F(first_fruitlet_distance_cm) F(bundling_point_px)
                            F(box_corners_px) F(bundling_point_m) F(camera_pose) F(range_m)
                                F(quality_flags) F(camera_id) F(frame_sequence) F(capture_time_ns))
DATETHIN_FIELDS(ThrowRequest, F(header) F(task_id) F(revision) F(landing_radius_m)
                                  F(landing_angle_deg) F(flight_model))
DATETHIN_FIELDS(MetaParameters,
                F(header) F(task_id) F(revision) F(kind) F(bunch_id) F(model_id) F(in_domain)
                    F(remaining_length_cm) F(fixed_length_cm) F(bundling_point_m) F(cut_direction)
                        F(goal_m) F(throw_angle_deg) F(throw_height_m) F(throw_radius_m)
                            F(duration_s) F(flight_model) F(capture_time_ns))
DATETHIN_FIELDS(Waypoint,
                F(t_s) F(position_m) F(velocity_m_s) F(acceleration_m_s2) F(tool_orientation))
DATETHIN_FIELDS(DmpParameters, F(formulation) F(alpha_z) F(beta_z) F(alpha_x) F(tau_s)
                                   F(basis_count) F(start_m) F(goal_m) F(weights))
DATETHIN_FIELDS(Trajectory,
                F(header) F(task_id) F(revision) F(kind) F(bunch_id) F(arm_id) F(start_time_ns)
                    F(replanned) F(dt_s) F(goal_m) F(remaining_length_cm) F(throw_angle_deg)
                        F(throw_height_m) F(throw_radius_m) F(flight_model) F(dmp) F(waypoints)
                            F(capture_time_ns))
DATETHIN_FIELDS(TaskOutcome,
                F(header) F(task_id) F(revision) F(kind) F(status) F(stage) F(reason) F(bunch_id)
                    F(arm_id) F(duration_s) F(movement_error_m) F(tracking_error_max_m) F(goal_m)
                        F(cut_position_m) F(planned_remaining_length_cm)
                            F(achieved_remaining_length_cm) F(true_remaining_length_cm)
                                F(fruits_left) F(fruits_target) F(release_position_m)
                                    F(release_velocity_m_s) F(landing_radius_m) F(landing_angle_deg)
                                        F(capture_time_ns))
DATETHIN_FIELDS(TaskCancel, F(header) F(task_id) F(reason))
DATETHIN_FIELDS(ArmState, F(header) F(arm_id) F(joint_position_rad) F(joint_velocity_rad_s)
                              F(tool_pose) F(tool_velocity_m_s) F(mode) F(active_task_id)
                                  F(active_revision) F(queue_length) F(tracking_error_m))
DATETHIN_FIELDS(SafetyStop, F(header) F(source) F(command) F(reason))
DATETHIN_FIELDS(Counter, F(name) F(value))
DATETHIN_FIELDS(ServiceStatus,
                F(header) F(service) F(instance) F(state) F(received) F(published) F(rejected)
                    F(dropped) F(last_error) F(last_error_time_ns) F(uptime_s) F(counters))
DATETHIN_FIELDS(SimClock, F(header) F(sim_time_ns) F(rate_factor))
#undef F
#undef DATETHIN_FIELDS

// A visitor that accepts any field, to ask whether a type has a field list.
struct AnyFieldVisitor {
  template <class T>
  void operator()(const char*, T&) {}
};

template <class S>
concept HasFields = requires(AnyFieldVisitor& v, S& s) {
  visit_fields(v, s);
};

}  // namespace datethin::dds
