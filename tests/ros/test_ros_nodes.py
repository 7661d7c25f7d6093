#!/usr/bin/python3
"""The ROS nodes end to end on a real master (ctest label `ros`; Debian's system Python, which has rospy).

A private `rosmaster --core` on a free loopback port, stopped on every exit. On the bundled depot map:
  - bad messages (an empty map, a rotated one, goals off the map, in another frame or not finite,
    odometry that is not finite or in a frame tf cannot bring to the map): the planner logs each,
    reports it on /flatnav/status, and still plans afterwards;
  - a goal: a nav_msgs/Path within 1 s that starts at the odometry pose and ends at the goal;
  - the simulation in lockstep: when the Path arrives, the robot's clock has not run on past the
    plan's start while it was planned;
  - the simulated robot (odometry in `odom`, which tf ties to `map`) then reaches the goal within 0.1 m, inside the lean limit (+ 0.25 deg) until
    the push and the emergency limit (10 deg) after it, with its footprint clear of the map's
    occupied cells at every odometry message; the lean read back from the odometry's orientation
    (the documented convention) is the lean the sim publishes;
  - the goal sent again while driving: the new plan starts with the robot's position and velocity;
  - a push on /flatnav/push mid-trip: a re-plan (rejoin or stop), a new Path, and the goal still reached.
Usage: test_ros_nodes.py NODE_DIR MAP_YAML
"""
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

LEAN_LIMIT_DEG = 5.0
FOOTPRINT_M = 0.25
# How much faster than the wall clock the simulation runs: 8, unless FLATNAV_ROS_RATE_FACTOR says
# (ros-test.sh runs the nodes built with ThreadSanitizer, several times slower, at 2).
RATE_FACTOR = float(os.environ.get("FLATNAV_ROS_RATE_FACTOR", "8"))
# A plan from a moving state takes over this far ahead on the plan's clock, whatever the rate.
SEARCH_HORIZON_S = 2.0


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read_map(yaml_path):
    """Occupied cell centres' grid, as the YAML reader sees it (trinary, default thresholds)."""
    spec = {}
    for line in open(yaml_path):
        if ":" in line:
            key, value = line.split(":", 1)
            spec[key.strip()] = value.split("#")[0].strip()
    image = os.path.join(os.path.dirname(yaml_path), spec["image"])
    data = open(image, "rb").read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while data[pos:pos + 1] != b"\n":
                pos += 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        fields.append(data[start:pos])
    pos += 1
    width, height, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    pixels = data[pos:pos + width * height]
    resolution = float(spec["resolution"])
    origin = [float(v) for v in spec["origin"].strip("[]").split(",")[:2]]
    negate = spec.get("negate", "0") not in ("0", "false")
    occupied, cells = set(), [0] * (width * height)  # cells: as map_server publishes them, row 0 at the origin
    for row in range(height):
        for ix in range(width):
            v = pixels[row * width + ix] * 255 // maxval
            shade = 255 - v if negate else v
            p = (255 - shade) / 255.0
            iy = height - 1 - row
            if p > float(spec.get("occupied_thresh", 0.65)):
                occupied.add((ix, iy))
                cells[iy * width + ix] = 100
            elif p >= float(spec.get("free_thresh", 0.196)):
                cells[iy * width + ix] = -1
    return resolution, origin, occupied, (width, height, cells)


def footprint_clear(grid, x, y):
    resolution, origin, occupied, _ = grid
    r = int(math.ceil(FOOTPRINT_M / resolution)) + 1
    cx, cy = int((x - origin[0]) / resolution), int((y - origin[1]) / resolution)
    for ix in range(cx - r, cx + r + 1):
        for iy in range(cy - r, cy + r + 1):
            if (ix, iy) not in occupied:
                continue
            x0, y0 = origin[0] + ix * resolution, origin[1] + iy * resolution
            dx = max(x0 - x, 0.0, x - x0 - resolution)
            dy = max(y0 - y, 0.0, y - y0 - resolution)
            if math.hypot(dx, dy) < FOOTPRINT_M:
                return False
    return True


class Master:
    """rosmaster --core on a free port, with the nodes; everything stopped on exit."""

    def __init__(self):
        self.port = free_port()
        self.env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % self.port, ROS_HOSTNAME="127.0.0.1",
                        ROS_LOG_DIR=tempfile.mkdtemp(prefix="flatnav-ros-log-"))
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_LOG_DIR")})
        self.procs = []
        self.logs = {}
        self.start("master", ["rosmaster", "--core", "-p", str(self.port)])
        deadline = time.time() + 10
        while time.time() < deadline:
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                    return
            except OSError:
                time.sleep(0.05)
        raise RuntimeError("rosmaster did not start")

    def start(self, name, argv):
        log = tempfile.NamedTemporaryFile(prefix="flatnav-%s-" % name, suffix=".log", delete=False)
        self.logs[name] = log.name
        p = subprocess.Popen(argv, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.procs.append((name, p))
        return p

    def restart(self):
        """A new rosmaster on the same port: it knows none of the nodes."""
        for name, p in self.procs:
            if name == "master":
                os.killpg(p.pid, signal.SIGTERM)
                p.wait(timeout=10)
        self.procs = [(n, p) for n, p in self.procs if n != "master"]
        self.start("master", ["rosmaster", "--core", "-p", str(self.port)])

    def returncode(self, name):
        return next(p.poll() for n, p in self.procs if n == name)

    def alive(self, name):
        return all(p.poll() is None for n, p in self.procs if n == name)

    def log(self, name):
        return open(self.logs[name]).read()

    def stop(self):
        for _, p in reversed(self.procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for _, p in reversed(self.procs):
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.odom, self.leans, self.paths, self.statuses = [], [], [], []
        self.odom_leans, self.lean_vectors = {}, {}
        self.velocities, self.trajectories = [], []
        self.frames = set()
        self.step_times = ""

    def on_odom(self, msg):
        if not all(map(math.isfinite, (msg.pose.pose.position.x, msg.pose.pose.position.y))):
            return  # the test's own bad message, not the robot
        q = msg.pose.pose.orientation  # roll = -lean_y, pitch = lean_x, no yaw
        roll = math.atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (q.w * q.y - q.z * q.x))))
        if msg.header.frame_id == "nowhere":
            return  # the test's own bad message
        with self.lock:
            self.frames.add((msg.header.frame_id, msg.child_frame_id))
            self.odom.append((msg.header.stamp.to_sec(), msg.pose.pose.position.x, msg.pose.pose.position.y))
            self.velocities.append((msg.twist.twist.linear.x, msg.twist.twist.linear.y))
            self.odom_leans[msg.header.stamp.to_sec()] = (pitch, -roll)

    def on_lean(self, msg):
        with self.lock:
            self.leans.append(math.hypot(msg.vector.x, msg.vector.y))
            self.lean_vectors[msg.header.stamp.to_sec()] = (msg.vector.x, msg.vector.y)

    def on_trajectory(self, msg):
        with self.lock:
            self.trajectories.append(msg)

    def on_path(self, msg):
        with self.lock:
            self.paths.append((time.time(), msg))

    def on_status(self, msg):
        with self.lock:
            self.statuses.append(msg.data)

    def on_step_times(self, msg):
        with self.lock:
            self.step_times = msg.data


def wait_for(condition, timeout_s, what):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if condition():
            return
        time.sleep(0.01)
    raise AssertionError("timed out (%.0f s wall) waiting for %s" % (timeout_s, what))


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def run_on_a_master(run, done):
    """`run(master, NODE_DIR, MAP_YAML, grid)` on a private master: the nodes' logs on a failure,
    every process stopped on any exit, `done` printed on success."""
    node_dir, map_yaml = sys.argv[1], sys.argv[2]
    grid = read_map(map_yaml)
    master = Master()
    try:
        run(master, node_dir, map_yaml, grid)
    except BaseException:
        for name in master.logs:
            if name != "master":
                sys.stderr.write("---- %s log ----\n%s\n" % (name, master.log(name)[-3000:]))
        raise
    finally:
        master.stop()
    print(done)


def main():
    run_on_a_master(run, "ros end to end: ok")


def run(master, node_dir, map_yaml, grid):
    subprocess.check_call(["rosparam", "set", "/use_sim_time", "true"], env=master.env)
    import rospy
    from geometry_msgs.msg import PoseStamped, Vector3, Vector3Stamped
    from nav_msgs.msg import OccupancyGrid, Odometry, Path
    from std_msgs.msg import Float64MultiArray, String

    master.start("map", [os.path.join(node_dir, "flatnav_map_node"), "_yaml:=" + map_yaml])
    # The simulation runs RATE_FACTOR times faster than the wall clock: the hand-over of a plan from a
    # moving state, SEARCH_HORIZON_S ahead on the plan's clock, is SEARCH_HORIZON_S / RATE_FACTOR of
    # wall time away, and its search gets three quarters of that.
    master.start("planner", [os.path.join(node_dir, "flatnav_planner_node"), "_search_horizon_s:=%g" % SEARCH_HORIZON_S,
                             "_moving_search_budget_ms:=%g" % (750.0 * SEARCH_HORIZON_S / RATE_FACTOR)])
    master.start("sim", [os.path.join(node_dir, "flatnav_sim_node"), "_start_x:=2.5", "_start_y:=2.0",
                         "_rate_factor:=%g" % RATE_FACTOR])
    rospy.init_node("flatnav_test", anonymous=True, disable_signals=True)
    rec = Recorder()
    rospy.Subscriber("/odom", Odometry, rec.on_odom, queue_size=100000)
    rospy.Subscriber("/flatnav/lean", Vector3Stamped, rec.on_lean, queue_size=100000)
    rospy.Subscriber("/flatnav/plan", Path, rec.on_path, queue_size=10)
    rospy.Subscriber("/flatnav/trajectory", Float64MultiArray, rec.on_trajectory, queue_size=10)
    rospy.Subscriber("/flatnav/status", String, rec.on_status, queue_size=100)
    rospy.Subscriber("/flatnav/step_times", String, rec.on_step_times, queue_size=10)
    goal_pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=10)
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=False)
    odom_pub = rospy.Publisher("/odom", Odometry, queue_size=10)
    push_pub = rospy.Publisher("/flatnav/push", Vector3, queue_size=10)
    # "odometry ok": the planner has placed the sim's odometry in the map (tf's map -> odom has come).
    wait_for(lambda: rec.odom and any("map ok" in s for s in rec.statuses) and any("odometry ok" in s for s in rec.statuses),
             15, "odometry and the map at the planner")
    # The planner and this test both subscribe to /odom: two connections to this test's publisher.
    wait_for(lambda: goal_pub.get_num_connections() > 0 and push_pub.get_num_connections() > 0 and
             map_pub.get_num_connections() > 0 and odom_pub.get_num_connections() > 1, 10,
             "the planner and the sim to subscribe")

    def goal(x, y, frame="map"):
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.w = 1.0
        return msg

    def expect_status(fragment, what):
        wait_for(lambda: any(fragment in s for s in rec.statuses), 5, what)

    # ---- Bad messages: each one logged and reported, the node still up.
    map_pub.publish(OccupancyGrid())
    expect_status("map rejected: the map is empty", "the empty map's rejection")
    rotated = OccupancyGrid()
    rotated.info.width, rotated.info.height, rotated.info.resolution = 2, 2, 0.05
    rotated.info.origin.orientation.z, rotated.info.origin.orientation.w = math.sin(0.25), math.cos(0.25)
    rotated.data = [0, 0, 0, 0]
    map_pub.publish(rotated)
    expect_status("map rejected: the map is rotated", "the rotated map's rejection")
    huge = OccupancyGrid()  # 40 x 40 cells of a kilometre: refused by its extent in lattice cells, the old map kept
    huge.info.width, huge.info.height, huge.info.resolution = 40, 40, 1000.0
    huge.info.origin.orientation.w = 1.0
    huge.data = [0] * 1600
    map_pub.publish(huge)
    expect_status("map rejected: the map spans", "the huge map's rejection")
    goal_pub.publish(goal(500.0, 500.0))
    expect_status("goal rejected: the goal is off the map", "the off-map goal's rejection")
    goal_pub.publish(goal(float("nan"), 3.0))
    expect_status("goal rejected: the goal is not finite", "the NaN goal's rejection")
    goal_pub.publish(goal(10.0, 5.0, frame="elsewhere"))
    expect_status("goal ignored: no transform from 'elsewhere' to 'map'", "the untransformable goal's rejection")
    bad = Odometry()
    bad.pose.pose.position.x = float("nan")
    odom_pub.publish(bad)
    wait_for(lambda: "odometry with a value that is not finite" in master.log("planner"), 5, "the NaN odometry's log line")
    expect_status("odometry ignored: a value is not finite", "the NaN odometry's status")
    lost = Odometry()
    lost.header.frame_id = "nowhere"
    lost.pose.pose.orientation.w = 1.0
    odom_pub.publish(lost)
    expect_status("odometry ignored: no transform from 'nowhere' to 'map'", "the untransformable odometry's status")
    check(master.alive("planner") and master.alive("sim"), "a node died on a bad message")
    for fragment in ("map rejected", "off the map", "not finite", "from 'elsewhere'"):
        check(fragment in master.log("planner"), "the planner did not log '%s'" % fragment)

    # ---- A goal: the Path within 1 s, from the odometry pose to the goal.
    target = (25.0, 7.3)
    with rec.lock:
        sent_paths = len(rec.paths)
        _, sx, sy = rec.odom[-1]
    sent = time.time()
    goal_pub.publish(goal(*target))
    wait_for(lambda: len(rec.paths) > sent_paths, 1.0, "the Path (1 s)")
    arrived_s, path = rec.paths[sent_paths]
    with rec.lock:
        odom_at_path = rec.odom[-1][0]
    expect_status('"plan ok"', "the planner's report of the plan")
    planned = [st for st in rec.statuses if '"plan ok"' in st]
    print("goal to Path: %.1f ms (wall, through the master); the planner's report: %s"
          % (1000.0 * (arrived_s - sent), planned[-1] if planned else "none"))
    first, last = path.poses[0].pose.position, path.poses[-1].pose.position
    check(math.hypot(first.x - sx, first.y - sy) < 0.01, "the Path starts at (%.3f, %.3f), not at the odometry (%.3f, %.3f)"
          % (first.x, first.y, sx, sy))
    check(math.hypot(last.x - target[0], last.y - target[1]) < 1e-6, "the Path ends at (%.3f, %.3f), %d poses; statuses %s"
          % (last.x, last.y, len(path.poses), rec.statuses))
    stamps = [p.header.stamp.to_sec() for p in path.poses]
    check(all(b > a for a, b in zip(stamps, stamps[1:])), "the Path's poses are not stamped in plan-time order")
    # Lockstep: while the plan was made (tens of ms of wall time, x8 in simulated time) the robot's
    # clock waited; it may have run on only the few steps since the Path was sent.
    check(odom_at_path - stamps[0] < 0.1, "the robot's clock ran %.3f s past the plan's start while it was planned"
          % (odom_at_path - stamps[0]))

    # ---- The goal sent again while driving: planned from the moving state, not from rest. The new
    # trajectory starts where the robot was at the plan's start, with its velocity (in lockstep, the
    # odometry the planner had is the latest one, give or take a control step).
    def speed():
        with rec.lock:
            return math.hypot(*rec.velocities[-1])
    with rec.lock:
        t_plan = rec.odom[-1][0]
    wait_for(lambda: rec.odom[-1][0] > t_plan + 3.0 and speed() > 0.3, 10, "3 s of driving")
    with rec.lock:
        paths_before_goal, trajectories_before_goal = len(rec.paths), len(rec.trajectories)
    goal_pub.publish(goal(*target))
    wait_for(lambda: len(rec.paths) > paths_before_goal and len(rec.trajectories) > trajectories_before_goal, 5,
             "the Path and trajectory of the goal sent while driving")
    with rec.lock:
        trajectory = rec.trajectories[-1]
        first = trajectory.data[trajectory.layout.data_offset:trajectory.layout.data_offset + 13]
        at_start = min(range(len(rec.odom)), key=lambda i: abs(rec.odom[i][0] - first[0]))
        _, x, y = rec.odom[at_start]
        vx, vy = rec.velocities[at_start]
    check(math.hypot(first[1] - x, first[2] - y) < 0.05 and math.hypot(first[3] - vx, first[4] - vy) < 0.05,
          "the plan of a goal sent while driving starts at (%.3f, %.3f) at (%.3f, %.3f) m/s, the robot at (%.3f, %.3f) "
          "at (%.3f, %.3f) m/s" % (first[1], first[2], first[3], first[4], x, y, vx, vy))
    print("goal while driving at %.2f m/s: planned from the moving state" % math.hypot(vx, vy))

    # ---- A push mid-trip: a re-plan and a new Path; then the goal.
    with rec.lock:
        t_goal = rec.odom[-1][0]
    wait_for(lambda: rec.odom[-1][0] > t_goal + 3.0, 10, "3 s more of driving")
    with rec.lock:
        paths_before_push, statuses_before_push, leans_before_push = len(rec.paths), len(rec.statuses), len(rec.leans)
    push = Vector3()
    push.x, push.y = 0.0, 0.4
    push_pub.publish(push)
    wait_for(lambda: any(("rejoin ok" in s or "stop ok" in s) for s in rec.statuses[statuses_before_push:]), 5,
             "a re-plan after the push")
    wait_for(lambda: len(rec.paths) > paths_before_push, 5, "a Path after the push")


    def at_goal():
        with rec.lock:
            _, x, y = rec.odom[-1]
        return math.hypot(x - target[0], y - target[1]) < 0.1 and any("arrived" in s for s in rec.statuses)
    wait_for(at_goal, 30, "the robot at the goal")
    with rec.lock:
        track, leans = list(rec.odom), list(rec.leans)
    check(max(leans) <= math.radians(10.0), "the pushed robot leaned %.2f deg" % math.degrees(max(leans)))
    unpushed = leans[:leans_before_push]
    check(max(unpushed) <= math.radians(LEAN_LIMIT_DEG + 0.25), "leaned %.2f deg before the push" % math.degrees(max(unpushed)))
    for t, x, y in track:
        check(footprint_clear(grid, x, y), "the footprint touches the map at t = %.3f s (%.3f, %.3f)" % (t, x, y))
    with rec.lock:
        common = [t for t in rec.lean_vectors if t in rec.odom_leans]
        worst = max(math.hypot(rec.odom_leans[t][0] - rec.lean_vectors[t][0], rec.odom_leans[t][1] - rec.lean_vectors[t][1])
                    for t in common)
    check(rec.frames == {("odom", "base_link")}, "the sim's odometry frames are %s, not odom -> base_link" % rec.frames)
    check(len(common) > 1000 and worst < 1e-9, "the odometry's orientation reads back the lean to %.3g rad (%d samples)"
          % (worst, len(common)))
    # ---- A new map (the same depot, sent again): the goal is planned again, a new Path.
    with rec.lock:
        paths_before_map = len(rec.paths)
    resolution, origin, _, (width, height, cells) = grid
    new_map = OccupancyGrid()
    new_map.header.frame_id = "map"
    new_map.info.width, new_map.info.height, new_map.info.resolution = width, height, resolution
    new_map.info.origin.position.x, new_map.info.origin.position.y = origin
    new_map.info.origin.orientation.w = 1.0
    new_map.data = cells
    map_pub.publish(new_map)
    expect_status("plan ok (new map)", "the re-plan on the new map")
    wait_for(lambda: len(rec.paths) > paths_before_map, 5, "a Path on the new map")
    end = rec.paths[-1][1].poses[-1].pose.position
    check(math.hypot(end.x - target[0], end.y - target[1]) < 1e-6, "the new map's Path does not end at the goal")
    # ---- A goal with no plan (inside a wall) drops the plan: an empty Path and trajectory, hold.
    with rec.lock:
        paths_before_wall = len(rec.paths)
    ix, iy = min(grid[2])
    goal_pub.publish(goal(origin[0] + (ix + 0.5) * resolution, origin[1] + (iy + 0.5) * resolution))
    expect_status("no plan: holding", "the hold after a goal without a plan")
    wait_for(lambda: len(rec.paths) > paths_before_wall, 5, "the empty Path")
    check(not rec.paths[-1][1].poses, "the Path after a dropped plan is not empty")
    check(any("goal rejected: no plan" in st for st in rec.statuses), "no status says why the goal has no plan")
    # ---- The rejected goal is forgotten: a new map brings no plan to it.
    with rec.lock:
        statuses_before_map, paths_before_map = len(rec.statuses), len(rec.paths)
    map_pub.publish(new_map)
    wait_for(lambda: any("map ok" in st for st in rec.statuses[statuses_before_map:]), 5, "the new map's acceptance")
    time.sleep(1.0)
    with rec.lock:
        check(not any("plan ok" in st or st == "planning" for st in rec.statuses[statuses_before_map:]),
              "a new map re-planned to the rejected goal: %s" % rec.statuses[statuses_before_map:])
        check(all(not p.poses for _, p in rec.paths[paths_before_map:]), "a Path to the rejected goal")
    wait_for(lambda: rec.step_times, 5, "the planner's step times")
    print("planner control step times: " + rec.step_times)  # the 2 ms target is measured here, not asserted
    check(master.alive("planner") and master.alive("sim") and master.alive("map"), "a node stopped")
    # ---- The master restarts: every node notices that it is forgotten and exits with code 3 (for
    # roslaunch's respawn), saying why.
    master.restart()
    wait_for(lambda: not any(master.alive(n) for n in ("planner", "sim", "map")), 15, "the nodes to exit")
    for name in ("planner", "sim", "map"):
        check(master.returncode(name) == 3, "%s exited with %s after the master restarted, not 3"
              % (name, master.returncode(name)))
        check("the ROS master restarted" in master.log(name), "%s did not log the master's restart" % name)


if __name__ == "__main__":
    main()
