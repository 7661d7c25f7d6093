#!/usr/bin/python3
"""`flatnav run --bag` read back by ROS's own tools (ctest label `ros`; Debian's system Python, which has
rosbag): flatnav writes bag 2.0 without ROS, so only ROS's reader can say the file is right.

One pushed trip on the bundled depot map, then:
  - `rosbag info` reads it, with the six topics;
  - the rosbag Python API reads every message, decoding it from the definitions the bag itself carries;
  - the counts: one map, one odometry and one lean per control period of simulation.csv, a Path for the
    first plan and for each re-plan that made one, a status line for the first plan and each re-plan,
    one push;
  - the values: the map cell for cell as map_server would publish the PGM, the odometry's position,
    velocity, lean (read back from the orientation by the documented convention) and time equal to
    simulation.csv, the lean topic equal to the same, the first Path from the start to the goal in
    plan-time order, the push as given at its time, the status lines' events.
Usage: test_trip_bag.py FLATNAV MAP_YAML
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ros_nodes import read_map  # noqa: E402  (the same map reading as the node test)

import rosbag  # noqa: E402

START, GOAL, PUSH = (2.5, 2.0), (25.0, 7.3), (8.0, 0.3, -0.2)
TOPICS = {"/map": "nav_msgs/OccupancyGrid", "/flatnav/plan": "nav_msgs/Path", "/odom": "nav_msgs/Odometry",
          "/flatnav/lean": "geometry_msgs/Vector3Stamped", "/flatnav/push": "geometry_msgs/Vector3",
          "/flatnav/status": "std_msgs/String"}


def check(condition, message):
    if not condition:
        print("FAIL: " + message)
        sys.exit(1)


def close(a, b):
    """Equal to simulation.csv's 9 significant digits."""
    return abs(a - b) <= 1e-8 * max(1.0, abs(b))


def lean_from_orientation(q):
    """The inverse of the convention: lean_x a rotation about +y, lean_y one about -x."""
    roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
    return pitch, -roll


def read_csv(path):
    lines = open(path).read().split("\n")
    names = lines[0].split(",")
    return [dict(zip(names, map(float, line.split(",")))) for line in lines[1:] if line]


def main():
    flatnav, map_yaml = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        bag_path = os.path.join(tmp, "trip.bag")
        run = subprocess.run([flatnav, "run", "--map", map_yaml, "--start", "%g,%g" % START, "--goal", "%g,%g" % GOAL,
                              "--push", "%g,%g,%g" % PUSH, "--out-dir", tmp, "--bag", bag_path],
                             capture_output=True, text=True, timeout=60)
        check(run.returncode == 0, "flatnav run failed: " + run.stderr)
        result = json.loads(run.stdout)
        check(result["bag"] == bag_path, "the JSON names the bag")
        log = read_csv(os.path.join(tmp, "simulation.csv"))
        plan = read_csv(os.path.join(tmp, "plan.csv"))

        info = subprocess.run(["rosbag", "info", bag_path], capture_output=True, text=True, timeout=30)
        check(info.returncode == 0, "rosbag info: " + info.stderr)
        for topic in TOPICS:
            check(topic in info.stdout, "rosbag info lists " + topic)

        bag = rosbag.Bag(bag_path)
        topic_info = bag.get_type_and_topic_info().topics
        check(set(topic_info) == set(TOPICS), "topics %s" % sorted(topic_info))
        for topic, msg_type in TOPICS.items():
            check(topic_info[topic].msg_type == msg_type, topic + " has type " + msg_type)
        messages = {topic: [] for topic in TOPICS}
        for topic, msg, t in bag.read_messages():
            messages[topic].append((msg, t.to_sec()))
        bag.close()

        replans = result["replans"]
        made_plans = result["rejoined"] + result["brakes"] + result["searches"]
        counts = {topic: len(m) for topic, m in messages.items()}
        print("bag: %d messages %s, %.1f MB" % (sum(counts.values()), counts, os.path.getsize(bag_path) / 1e6))
        check(counts["/map"] == 1, "one map")
        check(counts["/odom"] == len(log) and counts["/flatnav/lean"] == len(log),
              "one odometry and one lean per log row (%d, %d, %d)" % (counts["/odom"], counts["/flatnav/lean"], len(log)))
        check(replans >= 1, "the push was answered by a re-plan")
        check(counts["/flatnav/status"] == 1 + replans, "a status line per plan and re-plan")
        check(1 < counts["/flatnav/plan"] <= 1 + made_plans, "a Path for the first plan and the re-plans that made one")
        check(counts["/flatnav/push"] == 1, "one push")

        resolution, origin, _, (width, height, cells) = read_map(map_yaml)
        grid, t_map = messages["/map"][0]
        check((grid.info.width, grid.info.height) == (width, height), "the map's size")
        check(abs(grid.info.resolution - resolution) < 1e-6, "the map's resolution")
        check(abs(grid.info.origin.position.x - origin[0]) < 1e-9 and abs(grid.info.origin.position.y - origin[1]) < 1e-9,
              "the map's origin")
        check(list(grid.data) == cells, "the map cell for cell as map_server publishes the PGM")
        check(grid.header.frame_id == "map", "the map frame")

        t0 = messages["/odom"][0][1]
        check(abs(t_map - t0) < 1e-6, "the map at the start")
        for (odom, t), (lean, t_lean), row in zip(messages["/odom"], messages["/flatnav/lean"], log):
            p, v = odom.pose.pose.position, odom.twist.twist.linear
            check(abs(t - t0 - row["t"]) < 2e-6 and abs(t_lean - t) < 1e-9, "odometry time %g" % row["t"])
            check(abs(odom.header.stamp.to_sec() - t) < 1e-6, "the odometry's stamp is its bag time")
            check(close(p.x, row["x"]) and close(p.y, row["y"]) and close(v.x, row["vx"]) and close(v.y, row["vy"]),
                  "odometry position and velocity at %g s" % row["t"])
            lean_x, lean_y = lean_from_orientation(odom.pose.pose.orientation)
            check(close(lean_x, row["lean_x"]) and close(lean_y, row["lean_y"]), "orientation lean at %g s" % row["t"])
            check(close(odom.twist.twist.angular.y, row["lean_rate_x"]) and close(-odom.twist.twist.angular.x, row["lean_rate_y"]),
                  "lean rates at %g s" % row["t"])
            check(close(lean.vector.x, row["lean_x"]) and close(lean.vector.y, row["lean_y"]),
                  "the lean topic at %g s" % row["t"])
            check(odom.header.frame_id == "map" and odom.child_frame_id == "base_link", "odometry frames")

        first, t_first = messages["/flatnav/plan"][0]
        poses = first.poses
        check(abs(t_first - t0) < 1e-6, "the first plan at the start")
        check(math.hypot(poses[0].pose.position.x - START[0], poses[0].pose.position.y - START[1]) < 1e-9, "the Path starts at the start")
        check(math.hypot(poses[-1].pose.position.x - GOAL[0], poses[-1].pose.position.y - GOAL[1]) < 1e-6, "the Path ends at the goal")
        stamps = [p.header.stamp.to_sec() - t0 for p in poses]
        check(all(b > a for a, b in zip(stamps, stamps[1:])), "Path poses in plan-time order")
        check(abs(stamps[-1] - plan[-1]["t"]) < 1e-6, "the Path's last pose at the plan's end")
        for (path, t) in messages["/flatnav/plan"][1:]:
            check(t - t0 >= PUSH[0] - 1e-6, "re-plans come after the push")

        push, t_push = messages["/flatnav/push"][0]
        check(abs(t_push - t0 - PUSH[0]) < 1e-6 and abs(push.x - PUSH[1]) < 1e-12 and abs(push.y - PUSH[2]) < 1e-12,
              "the push as given")

        events = [json.loads(m.data)["event"] for m, _ in messages["/flatnav/status"]]
        check(events[0] == "plan ok", "the first status line: " + events[0])
        check(all(e.split()[0] in ("rejoin", "stop", "search") for e in events[1:]), "re-plan events %s" % events[1:])
    print("ok")


if __name__ == "__main__":
    main()
