# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The report's reading of a node's final counts (``polode_ros.tools.report``)."""

from polode_ros.nodes.ros_params import counts_text
from polode_ros.tools import report


def test_the_log_line_a_node_writes_is_the_one_read(tmp_path):
    counts = {'states_published': 601, 'commands_applied': 600, 'commands_late': 0}
    log = tmp_path / 'plant_sim.log'
    log.write_text('[INFO] [1.0] [plant_sim]: starting\n'
                   f"[INFO] [2.0] [plant_sim]: {report.FINAL_LINE['plant_sim']}"
                   + counts_text({**counts, 'commands_applied': 3}) + '\n'
                   f"[INFO] [3.0] [plant_sim]: {report.FINAL_LINE['plant_sim']}"
                   + counts_text(counts) + '\n', encoding='utf-8')
    got = report.final_counts(str(log), report.FINAL_LINE['plant_sim'])
    assert got == {k: str(v) for k, v in counts.items()}        # the last line's
    assert report.final_counts(str(tmp_path / 'absent.log'), 'run finished: ') == {}


def test_the_later_of_a_cumulative_count_wins():
    bag = {'commands_applied': '599', 'commands_late': '2', 'rss_kb': '81000'}
    log = {'commands_applied': '600', 'commands_late': '1', 'status': 'done'}
    got = report.merged(bag, log)
    # the bag missed the final report (599 < 600); the late count came after the log line
    assert got == {'commands_applied': '600', 'commands_late': '2', 'rss_kb': '81000',
                   'status': 'done'}
