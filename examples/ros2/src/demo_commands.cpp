// The node's planning without ROS: plan a motion with the C library, print
// its commands, and check that they integrate back to the goal (base_link
// twists held for their durations, each an arc about its instantaneous
// centre). Exit status 0 when they do to 1e-9 (metres and radians).
#include <cmath>
#include <cstdio>

#include "omnisynth_ros2/kiwi_commands.hpp"

int main() {
  const double pi = 3.14159265358979323846;
  // Wheels 15 cm from the centre, rims at most 1 m/s, base_link +x opposite
  // wheel 1, 3 cm wheels.
  const omnisynth_robot robot = {0.15, 1.0, pi, 0.03};
  const omnisynth_pose start = {0.0, 0.0, 0.0}, goal = {0.6, 0.2, 1.5};
  std::vector<omnisynth_command> cmds;
  try {
    cmds = omnisynth_ros2::plan_commands(robot, start, goal, 1.0 / 50.0);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  double x = start.x, y = start.y, yaw = start.theta;
  for (const auto &c : cmds) {
    std::printf("t=%.4f hold=%.4f seg=%zu twist=(%+.4f, %+.4f, %+.4f) rad/s=(%+.2f, %+.2f, %+.2f)\n",
                c.t, c.duration, c.segment, c.vx, c.vy, c.omega, c.wheel_rate[0],
                c.wheel_rate[1], c.wheel_rate[2]);
    const double vx = std::cos(yaw) * c.vx - std::sin(yaw) * c.vy;
    const double vy = std::sin(yaw) * c.vx + std::cos(yaw) * c.vy;
    if (std::fabs(c.omega) < 1e-12) {
      x += vx * c.duration;
      y += vy * c.duration;
    } else {
      const double cx = x - vy / c.omega, cy = y + vx / c.omega;
      const double a = c.omega * c.duration, dx = x - cx, dy = y - cy;
      x = cx + std::cos(a) * dx - std::sin(a) * dy;
      y = cy + std::sin(a) * dx + std::cos(a) * dy;
      yaw += a;
    }
  }
  const double miss = std::hypot(x - goal.x, y - goal.y);
  const double turn = std::remainder(yaw - goal.theta, 2.0 * pi);
  std::printf("%zu commands over %.4f s; integrated end misses the goal by %.2e m, %.2e rad\n",
              cmds.size(), cmds.back().t, miss, turn);
  return miss < 1e-9 && std::fabs(turn) < 1e-9 ? 0 : 1;
}
