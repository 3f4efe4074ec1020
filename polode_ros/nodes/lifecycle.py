# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The managed-node plumbing of ``controller`` and ``mr_damper_driver`` (``rclpy.lifecycle``).

A node built on :class:`Managed` declares its parameters in its constructor and nothing
else; the transitions do the rest, as the lifecycle standard (design.ros2.org, "Managed
nodes") says:

- configure: load and validate, build and compile, create the topics and timers
  (:meth:`configure_node`); a bad parameter fails the transition with its reason in one
  ERROR line, and the node stays unconfigured;
- activate: commands start (``self.active``);
- deactivate: the fail-safe command once (:meth:`fail_safe`), then silence;
- cleanup: the topics and timers of configure are destroyed (the bound inputs too),
  back to unconfigured;
- shutdown: the fail-safe if it was active, then as cleanup.

A transition the current state does not offer, asked for by id on the change_state service,
is refused (``success: false``) with one WARN line; rclpy's own callback raised and ended
the node.

With ``autostart`` (default true) the constructor configures and activates, so ``ros2 run``
works with no lifecycle manager; a configure that fails then ends the process with the
reason as one line.
"""

from polode_ros.errors import ConfigError, PolodeError
from polode_ros.nodes.bound_input import bound_inputs, destroy_inputs
from polode_ros.nodes.ros_params import NamesUndeclared
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

ENTITIES = (('publishers', 'destroy_publisher'), ('subscriptions', 'destroy_subscription'),
            ('timers', 'destroy_timer'), ('services', 'destroy_service'))


class Managed(NamesUndeclared, LifecycleNode):
    """A lifecycle node whose configure builds everything (see the module docstring)."""

    active = False
    active_text = 'commanding'
    configured = False
    autostarting = False
    configure_exception = None

    def configure_node(self):
        """Build the node's working parts (subclasses); raise PolodeError to refuse."""
        raise NotImplementedError

    def fail_safe(self):
        """Publish the fail-safe command (subclasses)."""

    def start(self):
        """Configure and activate now when ``autostart`` is set; else say what to do."""
        if not self.values['autostart']:
            self.get_logger().info(
                f'unconfigured (autostart false): ros2 lifecycle set '
                f'{self.get_fully_qualified_name()} configure, then activate')
            return
        self.autostarting = True
        try:
            if self.trigger_configure() != TransitionCallbackReturn.SUCCESS:
                raise self.configure_exception     # the process ends with it, in one line
        finally:
            self.autostarting = False
        self.trigger_activate()

    def _LifecycleNodeMixin__on_change_state(self, req, resp):    # noqa: N802 - rclpy's name
        """
        Refuse, in one WARN line, a transition the current state does not offer.

        rclpy's own service callback triggers any id it is given, and an id the state machine
        has no transition for from here (``ros2 service call .../change_state`` with
        ``{transition: {id: 2}}`` on an active node) raised inside the executor: a FATAL, a
        traceback and the node gone, with no fail-safe sent.  A label is resolved by rclpy,
        which already refuses one that is not offered.
        """
        offered = {t[0]: t[1] for t in self._state_machine.available_transitions}
        if not req.transition.label and req.transition.id not in offered:
            state = self._state_machine.current_state[1]
            self.get_logger().warn(
                f'transition {req.transition.id} refused: not available from {state} '
                f"(available: {', '.join(f'{i} {n}' for i, n in sorted(offered.items()))})")
            resp.success = False
            return resp
        return super()._LifecycleNodeMixin__on_change_state(req, resp)

    def _snapshot(self):
        snap = {kind: set(getattr(self, kind)) for kind, _ in ENTITIES}
        snap['bound_inputs'] = set(bound_inputs(self))     # waitables, not subscriptions
        return snap

    def _destroy_since(self, before):
        destroy_inputs(self, keep=before['bound_inputs'])
        for kind, destroy in ENTITIES:
            for entity in set(getattr(self, kind)) - before[kind]:
                getattr(self, destroy)(entity)

    def on_configure(self, state):
        """Build the node; FAILURE with the reason logged where a parameter is bad."""
        self._before = self._snapshot()
        try:
            self.configure_node()
        except (PolodeError, ValueError, TypeError) as err:
            self.configure_exception = err
            why = f'{err.key}: {err.reason}' if isinstance(err, ConfigError) else str(err)
        else:
            self.configured = True
            return TransitionCallbackReturn.SUCCESS
        self._destroy_since(self._before)
        if not self.autostarting:        # at start-up the process's one error line says it
            self.get_logger().error(f'configure failed: {why}')
        return TransitionCallbackReturn.FAILURE

    def on_activate(self, state):
        """Start commanding."""
        self.active = True
        self.get_logger().info(f'active: {self.active_text}')
        return super().on_activate(state)

    def on_deactivate(self, state):
        """Send the fail-safe command once, then fall silent."""
        self.fail_safe()
        self.active = False
        self.get_logger().info('inactive: fail-safe sent, silent')
        return super().on_deactivate(state)

    def on_cleanup(self, state):
        """Destroy what configure built: back to unconfigured."""
        self._destroy_since(self._before)
        self.configured = False
        return super().on_cleanup(state)

    def on_shutdown(self, state):
        """Send the fail-safe where it was active, then clean up."""
        if self.active:
            self.fail_safe()
            self.active = False
        if self.configured:
            self._destroy_since(self._before)
            self.configured = False
        return super().on_shutdown(state)
