#pragma once
// Prescribed rigid-body kinematics of a tool: translation with a smooth start ramp, or rotation
// about a fixed centre. Positions are always computed from the reference configuration with the
// exact pose at time t (no incremental update), so nothing drifts: a rotating point keeps its
// radius to round-off for any number of steps.
namespace cc::sph {

class RigidMotion {
 public:
  // Translation at velocity (vx, vy) [m/s], reached through a C1 ramp v(t) = V (1 - cos(pi t/ramp))/2
  // over ramp [s] (ramp = 0: instantaneous start).
  static RigidMotion translation(double vx, double vy, double ramp_s);
  // Rotation about (cx, cy) [m] at angular velocity omega [rad/s] (> 0 counter-clockwise), with the
  // same C1 ramp on omega. At t = 0 the tool is in its reference configuration.
  static RigidMotion rotation(double cx, double cy, double omega, double ramp_s);

  bool is_rotation() const { return rotation_; }
  double center_x() const { return cx_; }
  double center_y() const { return cy_; }
  double omega_nominal() const { return omega_; }

  // Ramp factor s(t) in [0, 1] and its time integral S(t) = int_0^t s [s].
  double ramp(double t) const;
  double ramp_integral(double t) const;

  // Rotation angle theta(t) [rad] and translation d(t) [m] of the pose x = c + R(theta)(X - c) + d.
  double angle(double t) const { return rotation_ ? omega_ * ramp_integral(t) : 0.0; }
  double offset_x(double t) const { return rotation_ ? 0.0 : vx_ * ramp_integral(t); }
  double offset_y(double t) const { return rotation_ ? 0.0 : vy_ * ramp_integral(t); }

  // Maps a reference point (X, Y) to its world position at time t.
  void place(double t, double X, double Y, double& x, double& y) const;
  // Maps a world point back to the reference frame at time t.
  void to_reference(double t, double x, double y, double& X, double& Y) const;
  // Velocity [m/s] of the rigid body's material point that is at world (x, y) at time t.
  void velocity(double t, double x, double y, double& vx, double& vy) const;

 private:
  bool rotation_ = false;
  double vx_ = 0, vy_ = 0, cx_ = 0, cy_ = 0, omega_ = 0, ramp_ = 0;
};

}  // namespace cc::sph
