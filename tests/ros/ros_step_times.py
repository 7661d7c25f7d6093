#!/usr/bin/python3
"""The planner node's control step at the robot's own rate: the depot trip on a private master, the
simulated robot at real time (rate_factor 1), pushed once at 8 s of driving, until it arrives; prints
the node's own /flatnav/step_times (p50, p99, p99.9 and max of the odometry callback over the trip).
Not a test (nothing is asserted): the measurement behind the ROS figure of the real-time issue.
Usage: ros_step_times.py NODE_DIR MAP_YAML [REALTIME_PRIORITY]   (about 45 s; the priority: the
planner's ~realtime_priority, SCHED_FIFO for its control step, 0 none)
"""
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ros_nodes import Master, Recorder, wait_for  # noqa: E402


def main():
    node_dir, map_yaml = sys.argv[1], sys.argv[2]
    priority = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    master = Master()
    try:
        subprocess.check_call(["rosparam", "set", "/use_sim_time", "true"], env=master.env)
        import rospy
        from geometry_msgs.msg import PoseStamped, Vector3
        from nav_msgs.msg import Odometry
        from std_msgs.msg import String
        master.start("map", [os.path.join(node_dir, "flatnav_map_node"), "_yaml:=" + map_yaml])
        master.start("planner", [os.path.join(node_dir, "flatnav_planner_node"), "_realtime_priority:=%d" % priority])
        master.start("sim", [os.path.join(node_dir, "flatnav_sim_node"), "_start_x:=2.5", "_start_y:=2.0", "_rate_factor:=1"])
        rospy.init_node("flatnav_step_times", anonymous=True, disable_signals=True)
        rec = Recorder()
        rospy.Subscriber("/odom", Odometry, rec.on_odom, queue_size=1000)
        rospy.Subscriber("/flatnav/status", String, rec.on_status, queue_size=100)
        rospy.Subscriber("/flatnav/step_times", String, rec.on_step_times, queue_size=10)
        goal_pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=10)
        push_pub = rospy.Publisher("/flatnav/push", Vector3, queue_size=10)
        wait_for(lambda: rec.odom and any("odometry ok" in s for s in rec.statuses), 15, "the planner's odometry")
        wait_for(lambda: goal_pub.get_num_connections() > 0 and push_pub.get_num_connections() > 0, 10, "subscribers")
        goal = PoseStamped()
        goal.header.frame_id = "map"
        goal.pose.position.x, goal.pose.position.y, goal.pose.orientation.w = 25.0, 7.3, 1.0
        goal_pub.publish(goal)
        wait_for(lambda: any('"plan ok"' in s for s in rec.statuses), 10, "the plan")
        time.sleep(8.0)
        push = Vector3()
        push.x, push.y = 0.3, -0.2
        push_pub.publish(push)
        wait_for(lambda: any("arrived" in s for s in rec.statuses), 90, "the robot at the goal")
        time.sleep(1.5)  # the next once-a-second report covers the whole trip
        print("events: " + ", ".join(s for s in rec.statuses if "ok" in s or "arrived" in s))
        print("planner control step times: " + rec.step_times)
    finally:
        master.stop()


if __name__ == "__main__":
    main()
