// A ROS 2 node that drives a kiwi robot to a goal along the exact
// time-optimal motion: on each goal_pose (geometry_msgs/PoseStamped, in the
// odometry frame) it takes the latest odom pose as the start, plans with the
// omnisynth C library and publishes the commands on cmd_vel
// (geometry_msgs/Twist in base_link), each at its own time, so the switches
// of the optimal motion are kept exactly; the last command stops the robot.
//
// Parameters: wheel_distance (m), rim_speed (m/s), forward (rad, from wheel
// 1's ray to base_link +x), wheel_radius (m), rate (Hz).
#include <chrono>
#include <memory>
#include <vector>

#include "geometry_msgs/msg/pose_stamped.hpp"
#include "geometry_msgs/msg/twist.hpp"
#include "nav_msgs/msg/odometry.hpp"
#include "omnisynth_ros2/kiwi_commands.hpp"
#include "rclcpp/rclcpp.hpp"
#include "tf2/utils.h"

class KiwiCmdVel : public rclcpp::Node {
 public:
  KiwiCmdVel() : Node("kiwi_cmd_vel") {
    robot_ = {declare_parameter("wheel_distance", 0.15), declare_parameter("rim_speed", 1.0),
              declare_parameter("forward", 0.0), declare_parameter("wheel_radius", 0.0)};
    rate_ = declare_parameter("rate", 50.0);
    cmd_vel_ = create_publisher<geometry_msgs::msg::Twist>("cmd_vel", 10);
    odom_ = create_subscription<nav_msgs::msg::Odometry>(
        "odom", 10, [this](nav_msgs::msg::Odometry::ConstSharedPtr m) { pose_ = m->pose.pose; });
    goal_ = create_subscription<geometry_msgs::msg::PoseStamped>(
        "goal_pose", 10, [this](geometry_msgs::msg::PoseStamped::ConstSharedPtr m) { plan(m->pose); });
  }

 private:
  void plan(const geometry_msgs::msg::Pose &goal) {
    const omnisynth_pose start = {pose_.position.x, pose_.position.y, tf2::getYaw(pose_.orientation)};
    const omnisynth_pose target = {goal.position.x, goal.position.y, tf2::getYaw(goal.orientation)};
    try {
      cmds_ = omnisynth_ros2::plan_commands(robot_, start, target, 1.0 / rate_);
    } catch (const std::exception &e) {
      RCLCPP_ERROR(get_logger(), "%s", e.what());
      return;
    }
    next_ = 0;
    t0_ = now();
    // Poll at 1 kHz and publish each command when its time comes.
    timer_ = create_wall_timer(std::chrono::milliseconds(1), [this] { step(); });
  }

  void step() {
    const double t = (now() - t0_).seconds();
    while (next_ < cmds_.size() && cmds_[next_].t <= t) {
      geometry_msgs::msg::Twist tw;
      tw.linear.x = cmds_[next_].vx;
      tw.linear.y = cmds_[next_].vy;
      tw.angular.z = cmds_[next_].omega;
      cmd_vel_->publish(tw);
      ++next_;
    }
    if (next_ == cmds_.size()) timer_->cancel();  // the last one was the stop
  }

  omnisynth_robot robot_{};
  double rate_ = 50.0;
  geometry_msgs::msg::Pose pose_;
  std::vector<omnisynth_command> cmds_;
  size_t next_ = 0;
  rclcpp::Time t0_;
  rclcpp::TimerBase::SharedPtr timer_;
  rclcpp::Publisher<geometry_msgs::msg::Twist>::SharedPtr cmd_vel_;
  rclcpp::Subscription<nav_msgs::msg::Odometry>::SharedPtr odom_;
  rclcpp::Subscription<geometry_msgs::msg::PoseStamped>::SharedPtr goal_;
};

int main(int argc, char **argv) {
  rclcpp::init(argc, argv);
  rclcpp::spin(std::make_shared<KiwiCmdVel>());
  rclcpp::shutdown();
  return 0;
}
