# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
One bound source per input: commands from one controller, states from one plant.

A source is an opaque identity (the DDS writer's GID, 16 bytes).  The binding is made by the
first valid message; messages of any other source are dropped and counted; the binding is
released when the bound source has been silent for ``timeout_s``, or on request, and the next
valid message binds again.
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

    """

    timeout_s: float
    bound: object = None
    last_s: float = None
    dropped: int = 0
    binds: int = 0
    releases: int = 0
    release_reason: str = ''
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

    def expire(self, now_s):
        """Release a bound source silent for longer than the timeout; True if released now."""
        if self.bound is not None and now_s - self.last_s > self.timeout_s:
            self.release('silent')
            return True
        return False

    def release(self, reason='requested'):
        """Forget the bound source; the next valid message binds."""
        if self.bound is not None:
            self.releases += 1
        self.bound = self.last_s = None
        self.release_reason = reason

    def others_active(self, now_s):
        """Count the other sources heard within the timeout."""
        return sum(1 for t in self.others.values() if now_s - t <= self.timeout_s)
