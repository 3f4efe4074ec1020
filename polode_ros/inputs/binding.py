# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
One bound source per input: commands from one controller, states from one plant.

A source is an opaque identity (the DDS writer's GID, 16 bytes).  The binding is made by the
first valid message; messages of any other source are dropped and counted; the binding is
released when the bound source has been silent for ``timeout_s``, or on request, and the next
valid message binds again.

Silence is judged by the reader, and a reader its machine starved hears nothing either: on a
loaded machine the bound plant's states can stop reaching the controller for longer than the
timeout while a rogue at 10 kHz fills the reader's queue, and the rogue's next state would
bind (a fault run with two CPU hogs: 97 commands answered a flood's states).  Where the node
can tell whether the bound source is still on the graph (``present``), a silent source that
is still there is held, up to ``hold_factor`` timeouts: a source that left (a plant that
ended, a node that stopped) is released at once, a crashed one, which the graph keeps until
its lease runs out, after the longer silence.
"""

from dataclasses import dataclass, field


OTHERS_KEPT = 16      # identities of other sources remembered (for the publisher count)


@dataclass
class SourceBinding:
    """
    The bound source of one input, and what the others sent.

    Parameters
    ----------
    timeout_s : float
        Silence of the bound source after which it is released (s, on the caller's clock).
    present : callable, optional
        ``present(source)``: True while the source is on the graph, False once it left,
        None where unknown (then silence releases it, as without ``present``).
    hold_factor : float
        Silence, in timeouts, after which a source still present is released too.

    Attributes
    ----------
    bound : bytes or None
        Identity of the bound source.
    dropped : int
        Messages dropped because another source sent them.
    binds : int
        Times a source was bound (the first one included).
    releases : int
        Times the binding was released (silence or request).
    held : int
        Times a silent source was kept bound because it was still present.

    """

    timeout_s: float
    present: object = None
    hold_factor: float = 10.0
    bound: object = None
    last_s: float = None
    dropped: int = 0
    binds: int = 0
    releases: int = 0
    release_reason: str = ''
    held: int = 0
    checked_s: float = None
    others: dict = field(default_factory=dict)

    def admits(self, source, now_s):
        """
        Whether a message of ``source`` at ``now_s`` may be examined; counts the dropped ones.

        An unknown source (None: identities unavailable) is always admitted.
        """
        self.expire(now_s)
        if source is None or self.bound is None or source == self.bound:
            return True
        self.dropped += 1
        if source not in self.others and len(self.others) >= OTHERS_KEPT:
            self.others.pop(min(self.others, key=self.others.get))
        self.others[source] = now_s
        return False

    def accept(self, source, now_s):
        """Record a valid message of an admitted ``source``: binds an unbound input."""
        if source is None:
            return
        if self.bound is None:
            self.bound = source
            self.binds += 1
            self.release_reason = ''
            self.others.pop(source, None)
        self.last_s = now_s
        self.checked_s = None

    def expire(self, now_s):
        """
        Release a bound source silent for longer than the timeout; True if released now.

        A source still present (``present``) is held up to ``hold_factor`` timeouts; the
        graph is asked at most once a timeout while it is held.
        """
        silent = None if self.bound is None else now_s - self.last_s
        if silent is None or silent <= self.timeout_s:
            return False
        if self.present is not None and silent <= self.hold_factor * self.timeout_s:
            if self.checked_s is not None and now_s - self.checked_s < self.timeout_s:
                return False
            self.checked_s = now_s
            if self.present(self.bound):
                self.held += 1
                return False
        self.release('silent')
        return True

    def release(self, reason='requested'):
        """Forget the bound source; the next valid message binds."""
        if self.bound is not None:
            self.releases += 1
        self.bound = self.last_s = self.checked_s = None
        self.release_reason = reason

    def others_active(self, now_s):
        """Count the other sources heard within the timeout."""
        return sum(1 for t in self.others.values() if now_s - t <= self.timeout_s)
