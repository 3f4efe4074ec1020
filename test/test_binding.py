# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One bound publisher per input: binding, release, bounded memory."""

from polode_ros.inputs.binding import OTHERS_KEPT, SourceBinding


def test_the_first_valid_message_binds_and_others_are_dropped():
    b = SourceBinding(timeout_s=0.5)
    assert b.admits(b'rogue', 0.0) and b.admits(b'plant', 0.0)   # nothing bound yet
    b.accept(b'plant', 0.0)
    assert b.bound == b'plant' and b.binds == 1
    assert not b.admits(b'rogue', 0.1) and b.dropped == 1
    assert b.admits(b'plant', 0.2)
    b.accept(b'plant', 0.2)
    assert b.others_active(0.3) == 1 and b.others_active(1.0) == 0


def test_silence_or_a_request_releases_the_binding():
    b = SourceBinding(timeout_s=0.5)
    b.accept(b'plant', 0.0)
    assert not b.admits(b'other', 0.4)
    assert b.admits(b'other', 0.6)           # the plant silent for longer than 0.5 s
    assert b.bound is None and b.releases == 1 and b.release_reason == 'silent'
    b.accept(b'other', 0.6)
    assert b.bound == b'other' and b.binds == 2 and b.release_reason == ''
    b.release()
    assert b.bound is None and b.release_reason == 'requested' and b.releases == 2


def test_unknown_identities_are_always_admitted_and_never_bind():
    b = SourceBinding(timeout_s=0.5)
    b.accept(None, 0.0)
    assert b.bound is None and b.admits(None, 0.1)


def test_memory_of_other_sources_is_bounded():
    b = SourceBinding(timeout_s=10.0)
    b.accept(b'plant', 0.0)
    for k in range(10 * OTHERS_KEPT):
        b.admits(bytes([k % 256, k // 256]), 0.001 * k)
    assert len(b.others) == OTHERS_KEPT and b.dropped == 10 * OTHERS_KEPT


def test_a_silent_source_still_on_the_graph_is_held_then_released():
    """A starved reader hears nothing from a live plant: silence alone must not rebind."""
    on_graph = {b'plant': True}
    asked = []

    def present(source):
        asked.append(source)
        return on_graph.get(source, False)
    b = SourceBinding(timeout_s=0.5, present=present)
    b.accept(b'plant', 0.0)
    assert not b.admits(b'rogue', 0.6) and b.bound == b'plant' and b.held == 1
    assert not b.admits(b'rogue', 0.7) and asked == [b'plant']   # asked once a timeout
    assert not b.admits(b'rogue', 1.2) and len(asked) == 2 and b.held == 2
    on_graph[b'plant'] = False                                   # the plant ended
    assert b.admits(b'rogue', 1.8) and b.bound is None and b.release_reason == 'silent'
    # a crashed source the graph still lists (its lease not run out) is released after
    # hold_factor timeouts of silence
    c = SourceBinding(timeout_s=0.5, present=lambda source: True)
    c.accept(b'plant', 0.0)
    assert not c.admits(b'other', 4.9)
    assert c.admits(b'other', 5.1) and c.bound is None
    # unknown presence (None) releases as silence always did
    d = SourceBinding(timeout_s=0.5, present=lambda source: None)
    d.accept(b'plant', 0.0)
    assert d.admits(b'other', 0.6) and d.bound is None
