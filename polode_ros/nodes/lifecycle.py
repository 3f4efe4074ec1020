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

With ``autostart`` (default true) the constructor configures and activates, so ``ros2 run``
works with no lifecycle manager; a configure that fails then ends the process with the
reason as one line.
"""

from polode_ros.errors import ConfigError, PolodeError
from polode_ros.nodes.bound_input import bound_inputs, destroy_inputs
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

ENTITIES = (('publishers', 'destroy_publisher'), ('subscriptions', 'destroy_subscription'),
            ('timers', 'destroy_timer'), ('services', 'destroy_service'))


class Managed(LifecycleNode):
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
