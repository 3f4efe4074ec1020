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
