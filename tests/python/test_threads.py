"""Two threads planning at once: each answer is the one a single thread gets."""
import threading

import flatnav

QUERIES = [((2.5, 2.0), (25.0, 7.3)), ((3.0, 10.0), (20.0, 3.0)), ((10.0, 2.0), (2.5, 12.0))]


def test_two_planners_on_two_threads_answer_as_one_thread_does(depot_yaml):
    depot = flatnav.load_map(depot_yaml)
    alone = [flatnav.Planner(depot).plan(s, g) for s, g in QUERIES]
    planners = [flatnav.Planner(depot), flatnav.Planner(depot)]
    answers = [[None] * len(QUERIES) for _ in planners]
    errors = []

    def work(i):
        try:
            for q, (s, g) in enumerate(QUERIES):
                answers[i][q] = planners[i].plan(s, g)
        except Exception as e:  # reported below, on the test's thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for per_thread in answers:
        for got, want in zip(per_thread, alone):
            assert got.status == want.status
            assert got.expansions == want.expansions
            assert got.duration_s == want.duration_s


def test_one_planner_shared_by_two_threads_takes_turns(depot_yaml):
    planner = flatnav.Planner(depot_yaml)
    results = []
    threads = [threading.Thread(target=lambda: results.append(planner.plan((2.5, 2.0), (25.0, 7.3))))
               for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [r.status for r in results] == ["ok", "ok"]
    assert results[0].duration_s == results[1].duration_s
