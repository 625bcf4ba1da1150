"""Stream omnisynth's time-optimal motion as geometry_msgs/Twist on cmd_vel (ROS 2).

`plan` needs only omnisynth and NumPy; `main` needs rclpy. Each command is
published at its own time: the samples come every 1/RATE seconds and at every
switch of the optimal motion, and the last one stops the robot.

    python3 ros2_cmd_vel.py 0.6 0.2 1.5     # goal x y yaw in base_link terms, from the origin
"""

import math
import sys
import time

import omnisynth

#: Wheels 15 cm from the centre, rims at most 1 m/s, base_link's +x axis
#: opposite wheel 1 (forward = pi), 3 cm wheels.
ROBOT = omnisynth.Robot(0.15, 1.0, forward=math.pi, wheel_radius=0.03)
RATE = 50.0  # Hz


def plan(goal, start=(0.0, 0.0, 0.0), robot=ROBOT, rate=RATE):
    """The optimal trajectory between base_link poses (x, y, yaw) and its commands."""
    traj = robot.solve_base(goal, start)
    return traj, traj.commands(1.0 / rate)


def main(argv):
    import rclpy
    from geometry_msgs.msg import Twist

    goal = tuple(float(v) for v in argv[1:4])
    _, cmds = plan(goal)
    rclpy.init()
    node = rclpy.create_node("kiwi_cmd_vel")
    pub = node.create_publisher(Twist, "cmd_vel", 10)
    t0 = time.monotonic()
    for t, (vx, vy, wz) in zip(cmds["t"], cmds["twist"]):
        time.sleep(max(0.0, t0 + t - time.monotonic()))
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(wz)
        pub.publish(msg)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main(sys.argv)
