// The omnisynth C library from C++: the time-optimal motion between two
// base_link poses of a kiwi robot, as velocity commands (REP 103 twists).
// Shared by the ROS 2 node (src/kiwi_cmd_vel_node.cpp) and the ROS-free demo
// (src/demo_commands.cpp).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "omnisynth.h"

namespace omnisynth_ros2 {

// A failed omnisynth call, with the library's message.
inline void check(int status, const char *what) {
  if (status != OMNISYNTH_OK) {
    throw std::runtime_error(std::string(what) + ": " + omnisynth_last_error());
  }
}

// The commands from `start` to `goal` (base_link poses: metres, yaw of
// base_link's +x axis), sampled every `dt` seconds and at every switch; the
// last one, at the end time, stops the robot.
inline std::vector<omnisynth_command> plan_commands(const omnisynth_robot &robot,
                                                    omnisynth_pose start,
                                                    omnisynth_pose goal, double dt) {
  omnisynth_pose ms, mg;
  check(omnisynth_robot_model_pose(robot, start, &ms), "start pose");
  check(omnisynth_robot_model_pose(robot, goal, &mg), "goal pose");
  omnisynth_trajectory *t = nullptr;
  check(omnisynth_solve(ms, mg, &t), "omnisynth_solve");
  size_t count = 0;
  // The first call only counts (BUFFER_TOO_SMALL is expected).
  omnisynth_trajectory_commands(t, robot, dt, nullptr, 0, &count);
  std::vector<omnisynth_command> out(count);
  int rc = omnisynth_trajectory_commands(t, robot, dt, out.data(), out.size(), &count);
  omnisynth_trajectory_free(t);
  check(rc, "omnisynth_trajectory_commands");
  return out;
}

}  // namespace omnisynth_ros2
