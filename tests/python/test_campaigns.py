"""Campaigns in shards: however a campaign is split, and wherever its shards run (here, or on a Dask
cluster of two local workers), the merged summary is the one `flatnav campaign` writes on the same
seed, but for the wall-clock figures."""
import json
import subprocess

import pytest

import flatnav
import flatnav.distributed

SPEC = dict(trips=8, seed=11, controllers=["cascaded"], rooms=1)


def deterministic(summary_json):
    timing = set(flatnav.campaign_timing_keys())

    def strip(x):
        return {k: strip(v) for k, v in x.items() if k not in timing} if isinstance(x, dict) else x

    return strip(json.loads(summary_json))


@pytest.fixture(scope="module")
def cli_summary(cli, depot_yaml, tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    done = subprocess.run([cli, "campaign", "--trips", "8", "--seed", "11", "--controllers", "cascaded", "--rooms", "1",
                           "--map", depot_yaml, "--jobs", "2", "--out-dir", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return (out / "campaign.json").read_text().strip()


def test_four_shards_merged_in_any_order_are_the_whole_campaign(cli_summary, depot_yaml):
    shards = [flatnav.campaign_shard(maps=[depot_yaml], shard=(k, 4), **SPEC) for k in (3, 1, 4, 2)]
    report = flatnav.merge_campaign(shards)
    assert report["all_ok"] and report["jobs"] > 8  # the pushed trips' unpushed twins too
    assert deterministic(report["summary_json"]) == deterministic(cli_summary)
    whole = flatnav.campaign(maps=[depot_yaml], **SPEC)
    assert deterministic(whole["summary_json"]) == deterministic(cli_summary)
    assert "<svg" in report["svg"] and report["trips_per_core_s"] > 0


def test_a_missing_repeated_or_foreign_shard_is_refused(depot_yaml):
    shards = [flatnav.campaign_shard(maps=[depot_yaml], shard=(k, 3), **SPEC) for k in (1, 2, 3)]
    with pytest.raises(flatnav.InputError, match="missing"):
        flatnav.merge_campaign(shards[:2])
    with pytest.raises(flatnav.InputError, match="twice"):
        flatnav.merge_campaign(shards + shards[:1])
    other = flatnav.campaign_shard(maps=[depot_yaml], shard=(3, 3), **dict(SPEC, seed=12))
    with pytest.raises(flatnav.InputError, match="different campaigns"):
        flatnav.merge_campaign(shards[:2] + [other])
    with pytest.raises(flatnav.InputError, match="not a flatnav campaign shard"):
        flatnav.merge_campaign(["{}"])
    with pytest.raises(flatnav.InputError, match="shard"):
        flatnav.campaign_shard(maps=[depot_yaml], shard=(4, 3), **SPEC)


def test_four_shards_on_a_dask_cluster_of_two_workers_are_the_whole_campaign(cli_summary, depot_yaml):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        report = flatnav.distributed.run_campaign(client, 4, maps=[depot_yaml], timeout_s=600, **SPEC)
    assert deterministic(report["summary_json"]) == deterministic(cli_summary)
    assert report["all_ok"]
