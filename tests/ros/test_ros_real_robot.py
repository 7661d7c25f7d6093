#!/usr/bin/python3
"""The ROS nodes as a real robot runs them (ctest label `ros`; Debian's system Python with rospy).

A private `rosmaster --core` on a free loopback port, /use_sim_time false: the sim node runs in real
time on the wall clock (it never waits for the planner), the planner on the stamps it is given. On
the bundled depot map:
  - wall clock: a goal is reached within 0.1 m, inside the lean limit (+ 0.25 deg), the footprint
    clear of the map at every odometry message;
  - the move_base action through actionlib's SimpleActionClient: a goal succeeds ("arrived"); a
    second goal preempts the first; a cancel brakes the robot to a stop inside the lean limit; a goal
    inside a wall is aborted with its reason; a goal in the `odom` frame (tf places it) succeeds;
  - /diagnostics reports the planner's state, and flatnav/status_history holds the events for a
    subscriber that comes late;
  - the odometry's covariances are set (an EKF refuses zeros).
Waits are on events (an action's result, a status), with generous wall-clock bounds for a loaded
machine. Usage: test_ros_real_robot.py NODE_DIR MAP_YAML
"""
import json
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ros_nodes import (FOOTPRINT_M, LEAN_LIMIT_DEG, Recorder, check, footprint_clear,  # noqa: E402
                            run_on_a_master, wait_for)

START = (2.5, 2.0)


def main():
    run_on_a_master(run, "ros real robot: ok")


def run(master, node_dir, map_yaml, grid):
    subprocess.check_call(["rosparam", "set", "/use_sim_time", "false"], env=master.env)
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64MultiArray, String

    master.start("map", [os.path.join(node_dir, "flatnav_map_node"), "_yaml:=" + map_yaml])
    # As on a robot: the control step on SCHED_FIFO (refused without the right, then it runs as before).
    master.start("planner", [os.path.join(node_dir, "flatnav_planner_node"), "_realtime_priority:=20"])
    master.start("sim", [os.path.join(node_dir, "flatnav_sim_node"), "_start_x:=%g" % START[0],
                         "_start_y:=%g" % START[1], "_laser:=true"])
    rospy.init_node("flatnav_real_robot_test", anonymous=True, disable_signals=True)
    rec = Recorder()
    covariances = []
    diagnostics = []
    rospy.Subscriber("/odom", Odometry, rec.on_odom, queue_size=100000)
    rospy.Subscriber("/odom", Odometry, lambda m: covariances.append((m.pose.covariance, m.twist.covariance)),
                     queue_size=10)
    rospy.Subscriber("/flatnav/lean", Vector3Stamped, rec.on_lean, queue_size=100000)
    rospy.Subscriber("/flatnav/status", String, rec.on_status, queue_size=100)
    rospy.Subscriber("/diagnostics", DiagnosticArray, diagnostics.append, queue_size=10)
    wait_for(lambda: rec.odom and any("odometry ok" in s for s in rec.statuses), 20, "odometry at the planner")
    stamp, _, _ = rec.odom[-1]
    check(abs(stamp - time.time()) < 5.0, "the odometry is stamped %.1f s off the wall clock" % (stamp - time.time()))
    pose_cov, twist_cov = covariances[-1]
    check(all(pose_cov[7 * i] > 0 for i in range(6)) and all(twist_cov[7 * i] > 0 for i in range(6)),
          "the odometry's covariances are not set: %s %s" % (pose_cov, twist_cov))

    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    check(client.wait_for_server(rospy.Duration(20.0)), "no move_base action server")

    def goal(x, y, frame="map", yaw=0.0):
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = frame
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = x, y
        g.target_pose.pose.orientation.z, g.target_pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        return g

    def position():
        with rec.lock:
            _, x, y = rec.odom[-1]
        return x, y

    def speed():
        with rec.lock:
            return math.hypot(*rec.velocities[-1])

    def lean_deg_since(n):
        with rec.lock:
            return math.degrees(max(rec.leans[n:], default=0.0))

    def result_of(what, timeout_s):
        check(client.wait_for_result(rospy.Duration(timeout_s)), "no result for %s in %.0f s" % (what, timeout_s))
        return client.get_state(), client.get_goal_status_text()

    # ---- Wall clock, through the action: a goal 3 m away succeeds, inside the lean limit.
    with rec.lock:
        odom_before, leans_before = len(rec.odom), len(rec.leans)
    client.send_goal(goal(5.5, 2.0, yaw=1.0))  # the yaw is ignored (and said once)
    state, text = result_of("the first goal", 40)
    check(state == GoalStatus.SUCCEEDED, "the first goal ended %d (%s), not SUCCEEDED" % (state, text))
    x, y = position()
    check(math.hypot(x - 5.5, y - 2.0) < 0.1, "the robot stands at (%.3f, %.3f), not at the goal" % (x, y))
    check(lean_deg_since(leans_before) <= LEAN_LIMIT_DEG + 0.25, "leaned %.2f deg on the way" % lean_deg_since(leans_before))
    with rec.lock:
        track = rec.odom[odom_before:]
    for t, px, py in track:
        check(footprint_clear(grid, px, py), "the footprint touches the map at (%.3f, %.3f)" % (px, py))
    check("orientation is ignored" in master.log("planner"), "the ignored yaw was not said")
    print("wall clock: goal reached at (%.3f, %.3f), %d odometry messages, lean at most %.2f deg"
          % (x, y, len(track), lean_deg_since(leans_before)))

    # ---- Preemption: a goal, then another (from a second client, as another part of a stack would
    # send it) before the first is reached; the first ends PREEMPTED, the second succeeds.
    other = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    check(other.wait_for_server(rospy.Duration(20.0)), "no move_base action server for the second client")
    client.send_goal(goal(12.0, 2.0))
    wait_for(lambda: speed() > 0.2, 20, "the robot to drive to the first goal")
    other.send_goal(goal(5.5, 3.5))
    state, text = result_of("the preempted goal", 10)
    check(state == GoalStatus.PREEMPTED, "the preempted goal ended %d (%s), not PREEMPTED" % (state, text))
    check(other.wait_for_result(rospy.Duration(40.0)), "no result for the preempting goal")
    check(other.get_state() == GoalStatus.SUCCEEDED, "the preempting goal ended %d (%s)"
          % (other.get_state(), other.get_goal_status_text()))

    # ---- Cancel: the robot brakes to a stop inside the lean limit and stays there.
    with rec.lock:
        leans_before = len(rec.leans)
    client.send_goal(goal(20.0, 2.0))
    wait_for(lambda: speed() > 0.4, 20, "the robot to drive to the goal it will cancel")
    client.cancel_goal()
    state, text = result_of("the cancelled goal", 10)
    check(state == GoalStatus.PREEMPTED, "the cancelled goal ended %d (%s), not PREEMPTED" % (state, text))
    check("braking" in text, "the cancelled goal's text says '%s'" % text)
    def standing():  # the last half second of odometry (500 Hz) all slower than 2 cm/s
        with rec.lock:
            recent = rec.velocities[-250:]
        return len(recent) == 250 and all(math.hypot(*v) < 0.02 for v in recent)
    wait_for(standing, 15, "the robot to stop")
    stopped_at = position()
    time.sleep(1.0)
    moved = math.hypot(position()[0] - stopped_at[0], position()[1] - stopped_at[1])
    check(moved < 0.02, "the robot moved %.3f m after its stop" % moved)
    check(lean_deg_since(leans_before) <= LEAN_LIMIT_DEG + 0.25, "leaned %.2f deg braking" % lean_deg_since(leans_before))
    print("cancel: stopped at (%.3f, %.3f)" % stopped_at)

    # ---- A goal inside a wall is aborted with its reason.
    resolution, origin, _, _ = grid
    ix, iy = min(grid[2])
    client.send_goal(goal(origin[0] + (ix + 0.5) * resolution, origin[1] + (iy + 0.5) * resolution))
    state, text = result_of("the goal in a wall", 10)
    check(state == GoalStatus.ABORTED and "collision" in text, "the goal in a wall ended %d (%s)" % (state, text))

    # ---- A goal in the odom frame (tf's map -> odom is the sim's identity) is placed and reached.
    client.send_goal(goal(stopped_at[0] - 1.0, stopped_at[1], frame="odom"))
    state, text = result_of("the goal in odom", 40)
    check(state == GoalStatus.SUCCEEDED, "the goal in odom ended %d (%s)" % (state, text))

    # ---- An obstacle in the sim's world that the planner's map lacks: the simulated laser sees it,
    # the plan it blocks is planned again, and the robot goes round it with no contact. Removed
    # again, the laser clears it, and a plan passes where it stood.
    obstacle = (8.0, 2.0, 0.3)
    obstacles_pub = rospy.Publisher("/flatnav/sim_obstacles", Float64MultiArray, queue_size=1, latch=True)
    client.send_goal(goal(5.5, 2.0))
    state, text = result_of("the goal before the obstacle", 40)
    check(state == GoalStatus.SUCCEEDED, "the goal before the obstacle ended %d (%s)" % (state, text))
    obstacles_pub.publish(Float64MultiArray(data=list(obstacle)))
    wait_for(lambda: "1 obstacle(s) in the world" in master.log("sim"), 5, "the obstacle in the sim's world")
    with rec.lock:
        odom_before, statuses_before = len(rec.odom), len(rec.statuses)
    client.send_goal(goal(11.0, 2.0))
    state, text = result_of("the goal past the obstacle", 60)
    check(state == GoalStatus.SUCCEEDED, "the goal past the obstacle ended %d (%s)" % (state, text))
    with rec.lock:
        track = rec.odom[odom_before:]
        statuses = rec.statuses[statuses_before:]
    closest = min(math.hypot(px - obstacle[0], py - obstacle[1]) - obstacle[2] for _, px, py in track)
    check(closest > FOOTPRINT_M, "the footprint came within %.3f m of the obstacle's centre line" % closest)
    detour = max(py for _, px, py in track)
    check(detour > obstacle[1] + obstacle[2], "the robot did not go round the obstacle (highest y %.2f)" % detour)
    replans = [st for st in statuses if "obstacle on the plan" in st]
    followed = [st for st in statuses if "plan round the obstacle followed" in st]
    # A plan made once the obstacle was seen needs no re-plan; a re-plan for it must be followed.
    check(followed or not replans, "a re-plan for the obstacle was never followed: %s" % statuses)
    print("obstacle: passed %.3f m clear of it (footprint %.2f m), %d re-plan(s) for it: %s; followed: %s"
          % (closest, FOOTPRINT_M, len(replans), replans[:2], followed[:2]))
    obstacles_pub.publish(Float64MultiArray(data=[]))
    wait_for(lambda: "0 obstacle(s) in the world" in master.log("sim"), 5, "the obstacle's removal")
    def obstacle_cells():
        return int({kv.key: kv.value for kv in diagnostics[-1].status[0].values}["obstacle_cells"]) \
            if diagnostics else 10**9
    wait_for(lambda: obstacle_cells() <= 3, 10, "the laser clearing the obstacle's cells")
    with rec.lock:
        odom_before = len(rec.odom)
    client.send_goal(goal(5.5, 2.0))
    state, text = result_of("the goal back through the obstacle's place", 60)
    check(state == GoalStatus.SUCCEEDED, "the goal back ended %d (%s)" % (state, text))
    count = len(diagnostics)
    wait_for(lambda: len(diagnostics) > count, 5, "the diagnostics after the way back")
    cells = obstacle_cells()
    check(cells <= 3, "%d cells of obstacles left in the planner's layer after the obstacle went" % cells)

    # ---- Health: diagnostics, and the status history a late subscriber reads.
    wait_for(lambda: diagnostics, 5, "/diagnostics")
    values = {kv.key: kv.value for kv in diagnostics[-1].status[0].values}
    check("control_step_max_ms" in values and "last_event" in values, "the diagnostics hold %s" % sorted(values))
    late = rospy.wait_for_message("/flatnav/status_history", String, timeout=5.0)
    events = [e["event"] for e in json.loads(late.data)]
    check("arrived" in events and "plan ok" in events, "the status history holds %s" % events)
    check(master.alive("planner") and master.alive("sim") and master.alive("map"), "a node stopped")
    print("diagnostics: %s" % ", ".join("%s=%s" % kv for kv in sorted(values.items())))


if __name__ == "__main__":
    main()
