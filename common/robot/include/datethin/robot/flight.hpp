#pragma once
// Flight of a released soft ball to the floor plane z = 0 (base frame, metres, seconds), for the
// throwing task (thesis 5.1.1; DESIGN 4.0, 4.6). Two models, both documented in docs/throwing.md:
//
// * ballistic: gravity only, closed form.
// * adapted:   the arm reaches lower release speeds for sideways throws (large |beta|) and for
// short
//              end radii (small R), so the release velocity is scaled by k(beta, R) <= 1; then the
//              soft ball flies with quadratic air drag, a = -g e_z - c |v| v, integrated by
//              fixed-step RK4 up to the floor crossing, which is located on the step's cubic
//              Hermite interpolant.
//
// The landing point is reported in cylindrical coordinates around the arm's base axis: radius r and
// angle alpha (degrees, from base +x towards +y). Pure functions, no state.

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace datethin::robot {

enum class FlightModel { ballistic, adapted };

const char* to_string(FlightModel model) noexcept;
/// "ballistic" or "adapted"; nullopt otherwise.
std::optional<FlightModel> flight_model_from_string(std::string_view name) noexcept;

/// The ball's state when the gripper lets go.
struct ReleaseState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

/// Where and when the ball reaches the floor.
struct Landing {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< z = 0
  double radius_m = 0.0;                                 ///< r = |(x, y)|
  double angle_deg = 0.0;                                ///< alpha = atan2(y, x)
  double flight_time_s = 0.0;
  Eigen::Vector3d launch_velocity_mps =
      Eigen::Vector3d::Zero();  ///< after the adapted model's speed factor
};

/// Constants of the adapted model (defaults: see docs/throwing.md for where they come from).
struct AdaptedFlightParameters {
  /// Speed factor k = clamp(1 - angle_penalty (beta / angle_reference)^2
  ///                          - radius_penalty max(0, (radius_reference - R) / radius_span),
  ///                          min_factor, 1).
  double angle_penalty = 0.25;
  double angle_reference_deg = 45.0;
  double radius_penalty = 0.20;
  double radius_reference_m = 0.70;
  double radius_span_m = 0.20;
  double min_factor = 0.2;
  /// Quadratic drag per unit mass, c = rho C_d A / (2 m), 1/m: a 10 cm, 12 g sponge ball in air
  /// (rho 1.2 kg/m^3, C_d 0.47) gives 0.184 1/m.
  double drag_per_m = 0.184;
  double step_s = 1e-3;      ///< RK4 step
  double max_time_s = 10.0;  ///< a flight longer than this is refused (nullopt)
};

struct FlightParameters {
  double gravity_mps2 = 9.81;
  AdaptedFlightParameters adapted{};
};

/// Cylindrical landing coordinates of a floor point.
Landing landing_at(const Eigen::Vector3d& floor_point_m, double flight_time_s,
                   const Eigen::Vector3d& launch_velocity_mps);

/// Drag-free flight: z(t) = z0 + vz t - g t^2 / 2 = 0 at its later root. nullopt when the release
/// is below the floor or not finite.
std::optional<Landing> ballistic_landing(const ReleaseState& release, double gravity_mps2 = 9.81);

/// Flight with quadratic drag `drag_per_m` (0 allowed), fixed-step RK4, floor crossing on the cubic
/// Hermite interpolant of the last step. nullopt when below the floor, not finite or longer than
/// max_time_s.
std::optional<Landing> drag_landing(const ReleaseState& release, double drag_per_m,
                                    double gravity_mps2, double step_s, double max_time_s);

/// The adapted model's release speed factor k(beta, R) in [min_factor, 1].
double release_speed_factor(const AdaptedFlightParameters& parameters, double throw_angle_deg,
                            double throw_radius_m);

/// Adapted model: release velocity scaled by k(beta, R), then drag_landing.
std::optional<Landing> adapted_landing(const ReleaseState& release, double throw_angle_deg,
                                       double throw_radius_m,
                                       const AdaptedFlightParameters& parameters = {},
                                       double gravity_mps2 = 9.81);

/// Either model; beta and R are the throw's meta parameters (the ballistic model ignores them).
std::optional<Landing> land(FlightModel model, const ReleaseState& release, double throw_angle_deg,
                            double throw_radius_m, const FlightParameters& parameters = {});

}  // namespace datethin::robot
