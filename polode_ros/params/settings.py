# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The nodes' parameters: declarations with descriptors, validation, and translation.

Each parameter is declared here once, with its type, range, description and whether it is
read-only; the same table validates changes at run time (a set-parameters callback refuses
a bad value with a reason and the node keeps the old one) and turns the values into the
library's plant and controller descriptions.  ``read_params_file`` gives the same values
from a ``--params-file`` YAML without ROS, which the tests use for the offline reference.

Every parameter has a real default.  Where it depends on the model (the dampers, their
bounds, the roll frequency) it is derived from the parameters declared before it: the
``model`` is declared first, so ``-p model:=half_car_mdss`` alone gives that model's four
dampers, bounds and frequency, and ``ros2 param describe`` shows the derived value.
"""

import array
from dataclasses import dataclass
import functools
import math

import numpy as np
from polode_ros import yaml_loader
from polode_ros.errors import ConfigError
from polode_ros.mechanics.elements.mr_damper import STEP as MR_STEP
import yaml


@dataclass(frozen=True)
class Param:
    """
    One declared parameter.

    ``default`` is the value, or ``None`` where ``derive(values)`` computes it from the
    parameters before it; ``kind`` (``double[]``, ``string[]``) types a default that may be
    an empty list; ``default_text`` says in words what a derived default is.
    """

    name: str
    default: object
    description: str
    read_only: bool = False
    low: float = None
    high: float = None
    choices: tuple = None
    kind: str = None
    derive: object = None
    default_text: str = None


@functools.lru_cache(maxsize=8)
def _mech(name):
    from polode_ros.models import load_model
    return load_model(name)


def _model_list(attr):
    def derive(v):
        value = getattr(_mech(v['model']), attr)
        return [float(x) for x in value] if attr != 'dampers' else list(value)
    return derive


def _roll_hz(v):
    from polode_ros.mechanics.diagnostics import roll_frequency
    freq, _ = roll_frequency(_mech(v['frequency_model']))
    return float(freq)


def _fallback(v):
    nominal = _mech(v['model']).u_nominal
    if len(v['u_min']) != nominal.size or len(v['u_max']) != nominal.size:
        return nominal.tolist()         # the bounds' length is refused with its reason later
    return np.clip(nominal, v['u_min'], v['u_max']).tolist()


def _actuator(v):
    return 'mr' if is_mr(_mech(v['model'])) else 'ideal'


STEP = 0.001


def _step(v):
    return MR_STEP if is_mr(_mech(v['model'])) else STEP


def is_mr(mech):
    """Tell whether a model's tunable dampers are MR dampers (commanded in coil current)."""
    return 'mr_damper' in mech.damper_kinds


def check_actuator(mech, actuator):
    """Refuse an ``actuator`` parameter that the model's dampers do not have."""
    if (actuator == 'mr') != is_mr(mech):
        if actuator == 'mr':
            raise ConfigError('parameters', 'actuator', f'mr: the model {mech.name} has no MR '
                              'dampers (an MR model: model:=half_car_dass_tires_mr)')
        raise ConfigError('parameters', 'actuator', f'ideal: the model {mech.name} has MR '
                          'dampers, commanded in coil current (actuator:=mr)')


# parameters every polode node has (the lifecycle nodes also AUTOSTART)
DIAGNOSTICS_RATE = Param('diagnostics_rate', 2.0, 'diagnostics per second of wall time (0: '
                         'none)', False, 0.0, 100.0)
EXECUTOR = Param('executor', None, "how the node takes its callbacks: events (rclpy's "
                 'EventsExecutor, driven by spin_once: the fastest measured, bench --ros-loop) '
                 'or single (the single-threaded executor); on both the bound inputs tell '
                 'their publishers apart: another publisher is dropped unseen', True,
                 kind='string', choices=('events', 'single'),
                 derive=lambda v: 'events' if v['state_qos'] == 'sensor_data' else 'single',
                 default_text='events with sensor_data states (realtime), single with '
                 'reliable ones (lockstep)')
COMMAND_QOS = Param('command_qos', 'reliable', 'QoS the damping command is written with: '
                    "reliable (the contract's, keep the last one: reliable and best-effort "
                    'readers match it) or best_effort (no acknowledgements; only best-effort '
                    'readers match)', True, choices=('reliable', 'best_effort'))
CPU_AFFINITY = Param('cpu_affinity', -1, 'pin the process to this CPU (-1: leave it to the '
                     'operating system)', True, -1, 1023)
REALTIME_PRIORITY = Param('realtime_priority', 0, "run every thread of the process (rclpy's and "
                          "the middleware's) under SCHED_FIFO at this priority, 1-99 (0: the "
                          'normal scheduler; needs CAP_SYS_NICE or an rtprio limit, ulimit -r)',
                          True, 0, 99)
STRICT_PARAMS = Param('strict_params', False, 'refuse to start when a params file sets an '
                      'unknown parameter or has a section that matches no polode node (else '
                      'one WARN line)', True)
AUTOSTART = Param('autostart', True, 'configure and activate at start (false: wait for ros2 '
                  'lifecycle set)', True)


# what every lifecycle node (controller, mr_damper_driver, state_estimator) ends its table with
LIFECYCLE_NODE = (AUTOSTART, DIAGNOSTICS_RATE, EXECUTOR, CPU_AFFINITY, REALTIME_PRIORITY,
                  STRICT_PARAMS)

PLANT = (
    Param('model', 'half_car_dass', 'mechanism file (config name or path)', True),
    Param('actuator', None, 'ideal (the commanded damping acts at once; or through the '
          "model's own damper law, a lag) or mr (MR dampers: the plant takes coil currents, A, "
          'on coil_current from mr_damper_driver, and its bounds and passive values are '
          'currents)', True, kind='string', choices=('ideal', 'mr'), derive=_actuator,
          default_text="mr where the model's dampers are MR dampers, else ideal"),
    Param('damper_names', None, 'damper order of the command topic; must equal the '
          "model's dampers", True, kind='string[]', derive=_model_list('dampers'),
          default_text="the model's dampers"),
    Param('timing_mode', 'realtime', 'realtime (wall clock, ROS-time stamps) or lockstep '
          '(one period per command, simulated time on /clock)', True,
          choices=('realtime', 'lockstep')),
    Param('step', None, 'integrator step, s', True, 1e-5, 0.1, kind='double', derive=_step,
          default_text=f'{STEP} s; {MR_STEP} s for a model with MR dampers'),
    Param('control_period', 0.005, 'state publication and command period, s', True,
          1e-4, 1.0),
    Param('duration', math.inf, 'simulated time to run, s (inf: until shutdown, or the '
          'length of a scenario)', True, 1e-3, math.inf),
    Param('excitation_amplitude', 2000.0, 'amplitude of the lateral force F = A sin(2 pi f t) '
          'at the force point, N', False, -1e6, 1e6),
    Param('frequency_model', None, 'model whose damped roll frequency at nominal damping is '
          'the default excitation_frequency', True, kind='string', derive=lambda v: v['model'],
          default_text='the model'),
    Param('excitation_frequency', None, 'f, Hz', True, 1e-3, 1e3, kind='double',
          derive=_roll_hz,
          default_text="frequency_model's damped roll frequency at nominal damping"),
    Param('scenario', '', 'a test-track scenario of scenario_file by name (a road, an event, '
          'a manoeuvre or the paper force; the model must have its inputs); empty: the '
          'harmonic force of excitation_amplitude and excitation_frequency', True,
          kind='string'),
    Param('scenario_file', 'study_track', 'track file the scenario is read from (config name '
          'or path)', True),
    Param('u_min', None, 'lowest damping the plant accepts per damper, N s/m', kind='double[]',
          derive=_model_list('u_min'), default_text="the model's lower bounds"),
    Param('u_max', None, 'highest damping the plant accepts per damper, N s/m',
          kind='double[]', derive=_model_list('u_max'), default_text="the model's upper bounds"),
    Param('passive_damping', None, 'damping applied when no command has come within '
          'command_timeout, N s/m', kind='double[]', derive=_model_list('u_nominal'),
          default_text="the model's nominal damping"),
    Param('hold_damping', None, 'per damper: a value > 0 locks it at that damping until '
          'hold_until, 0 leaves it to the command (the paper locks LTDs at 1e7-1e8 N s/m)', True,
          kind='double[]', derive=lambda v: [0.0] * len(_mech(v['model']).dampers),
          default_text='0 for every damper'),
    Param('hold_until', 0.0, 'end of the hold, s of plant time', True, 0.0, 1e5),
    Param('command_timeout', 0.5, 'realtime: age of the last command after which the '
          'passive damping is applied, s (wall time)', False, 1e-4, 60.0),
    Param('lockstep_timeout', 0.0, 'lockstep: wall time to wait for the answer to a state '
          'before the passive damping steps the plant, s; 0 waits as long as it takes (a '
          'busy machine cannot change the run)', True, 0.0, 3600.0),
    Param('on_divergence', 'reset', 'when the mechanism leaves its range: ERROR diagnostics, '
          'passive damping, then reset (to the initial state at rest, time going on) or hold '
          '(the last valid configuration, at rest)', False, choices=('reset', 'hold')),
    Param('start_subscribers', None, 'subscribers the state topic must have before the run '
          'starts', True, 0, 100, kind='integer',
          derive=lambda v: 1 if v['timing_mode'] == 'lockstep' else 0,
          default_text='1 in lockstep, 0 in realtime'),
    Param('start_reader_subscribers', 0, 'subscribers each topic a state estimator reads '
          '(the external force, the applied damping, every sensor) must have before the run '
          'starts: the estimator and any recorder (a reader matched late misses the first '
          'messages, and a lockstep loop waits for them)', True, 0, 100),
    Param('start_timeout', 60.0, 'wall time to wait for them, s', True, 0.0, 3600.0),
    Param('inputs_on', None, "where the model's known inputs (the force, a frame "
          "acceleration) travel: topics (the contract's external_force, frame_acceleration), "
          "state (as entries of the state's JointState named by those keys, the magnitude "
          'as effort: one message fewer per period) or both', True, kind='string',
          choices=('topics', 'state', 'both'),
          derive=lambda v: 'state' if v['timing_mode'] == 'realtime' else 'topics',
          default_text='state in realtime (bench --ros-loop), topics in lockstep'),
    Param('applied_every', 1, 'publish the applied damping (with MR dampers also their '
          'forces) every this many periods; 0: never (fewer messages per period)', True, 0,
          1000000),
    Param('sensors', '', "the car's sensors, a sensors file (config name or path: sensors, "
          'sensors_unsprung), sampled from the true state on their own grids with their '
          'noise and published on polode/imu, polode/strut_travel and '
          "polode/wheel_acceleration once their latency has passed; '': none", True),
    Param('sensor_seed', 0, "seed of the sensors' noise, dropouts and bias draws", True, 0,
          2147483647),
    Param('state_qos', None, 'QoS of the state and input publishers: sensor_data (best effort) '
          'or reliable', True, kind='string', choices=('sensor_data', 'reliable'),
          derive=lambda v: 'sensor_data' if v['timing_mode'] == 'realtime' else 'reliable',
          default_text='sensor_data in realtime, reliable in lockstep'),
    Param('command_qos', None, 'QoS the command is read with: reliable or best_effort (it '
          'matches a reliable or a best-effort writer; a lost command is the previous one '
          'applied over that period, counted late)', True, kind='string',
          choices=('reliable', 'best_effort'),
          derive=lambda v: 'best_effort' if v['timing_mode'] == 'realtime' else 'reliable',
          default_text='best_effort in realtime (bench --ros-loop), reliable in lockstep'),
    Param('exit_when_done', True, 'shut the node down at the end of a finite duration', True),
    DIAGNOSTICS_RATE,
    EXECUTOR,
    CPU_AFFINITY,
    REALTIME_PRIORITY,
    STRICT_PARAMS,
)

CONTROLLER = (
    Param('model', 'half_car_dass', 'mechanism file the controller models the plant with',
          True),
    Param('damper_names', None, "damper order of the command; must equal the model's "
          'dampers', True, kind='string[]', derive=_model_list('dampers'),
          default_text="the model's dampers"),
    Param('controller_type', 'lqr', 'lqr (successive-linearization LQR), passive, skyhook, '
          'clipped_lqr, groundhook, add, sh_add or mpc (successive-linearization MPC)', True,
          choices=('lqr', 'passive', 'skyhook', 'clipped_lqr', 'groundhook', 'add', 'sh_add',
                   'mpc')),
    Param('q_state_names', ['phi', 'phi_dot'], 'state names weighted by q_weights'),
    Param('q_weights', [1.0e4, 400.0], 'diagonal state weights Q, same order'),
    Param('r_weight', 1.0, 'weight R on damping / u_max', False, 1e-12, 1e12),
    Param('u_min', None, 'lower bound per damper, N s/m', kind='double[]',
          derive=_model_list('u_min'), default_text="the model's lower bounds"),
    Param('u_max', None, 'upper bound per damper, N s/m; u_min = u_max holds a damper',
          kind='double[]', derive=_model_list('u_max'), default_text="the model's upper bounds"),
    Param('fallback_damping', None, 'safe damping per damper, N s/m (clipped into the '
          'bounds)', kind='double[]', derive=_fallback,
          default_text="the model's nominal damping within the bounds"),
    Param('window', [0.0, 1.0e9], 'control window [t_on, t_off], s of plant time from the '
          'first state of the run; outside it the fallback damping is commanded'),
    Param('riccati', 'care_warm', 'care, care_warm or finite', False,
          choices=('care', 'care_warm', 'finite')),
    Param('horizon', 1.0, 'receding horizon T_h for riccati = finite, s', False, 1e-3, 100.0),
    Param('reference_hold', [], 'coordinates held at their measured values in x_r (MDSS: '
          'x_G, y_G, eq. 88)', kind='string[]'),
    Param('stroke_velocity_min', 1e-4, 'below this stroke speed the dampers have no '
          'authority (B ~ 0): fallback, m/s', False, 0.0, 10.0),
    Param('passive_u', 'nominal', 'controller_type passive: nominal, max or min', False,
          choices=('nominal', 'max', 'min')),
    Param('skyhook_mode', 'on_off', 'controller_type skyhook: on_off or continuous', False,
          choices=('on_off', 'continuous')),
    Param('c_sky', 2.0e4, 'skyhook roll damping, N m s/rad', False, 0.0, 1e9),
    Param('sh_add_alpha', 12.566370614359172, 'controller_type sh_add: crossover between '
          'skyhook and ADD, rad/s', False, 1e-3, 1e4),
    Param('mpc_horizon_steps', 20, 'controller_type mpc: the horizon N, control periods',
          False, 1, 500),
    Param('mpc_r_delta', 0.0, 'controller_type mpc: weight on the change of damping / u_max '
          'from one period to the next', False, 0.0, 1e12),
    Param('state_timeout', 0.5, 'wall time without a valid state after which the fallback '
          'is published and diagnostics report ERROR; a state stamped longer ago than this on '
          'the node clock is refused as stale, s', False, 1e-3, 60.0),
    Param('state_qos', 'sensor_data', 'QoS of the state and force subscriptions: sensor_data '
          '(best effort, a realtime plant) or reliable (a lockstep plant)', True,
          choices=('sensor_data', 'reliable')),
    COMMAND_QOS,
    Param('step_budget', None, 'riccati = care_warm: the time a step may take, s (0: none); '
          'where the linearization leaves no room for a warm Newton-Kleinman solve, or it '
          'does not converge, the last good gain acts on this linearization and a deadline '
          'miss is counted', True, 0.0, 1.0, kind='double',
          derive=lambda v: 1.75e-4 if v['state_qos'] == 'sensor_data' else 0.0,
          default_text='175 us with sensor_data states (a realtime plant); 0 with reliable '
          'ones (a lockstep plant: its runs reproduce exactly)'),
    Param('roll_centre_every', 1, 'publish the roll centre with every this many commands; 0: '
          'never (fewer messages per period; the diagnostics still report it)', True, 0,
          1000000),
    Param('input_wait', 'stamp', "how a state meets the model's known inputs (force, frame "
          'acceleration): stamp (it waits for the inputs of its own stamp, while they have '
          'publishers) or latest (it is answered at once with the newest inputs received)',
          True, choices=('stamp', 'latest')),
    Param('start_subscribers', 0, 'commands begin once the command topic has this many '
          'subscribers (the plant or damper driver, plus any recorder); a state before that is '
          'counted unanswered', True, 0, 100),
    Param('step_deadline', 1.0, 'time from a state to its command beyond which the command is '
          'counted late (late_steps), in state periods (measured from the stamps)', False, 0.01,
          1e3),
    Param('actuator_time_constant', 0.0, "the dampers' first-order lag tau as the "
          'controller models it, s (0: ideal, the command acts at once)', True, 0.0, 10.0),
    Param('control_period', 0.005, "the commands' period, s (the lag model's step)", True,
          1e-4, 1.0),
    Param('lag_compensation', False, 'with a lag: command what lands the applied damping on '
          "the decision at the period's end", True),
    Param('damping_feedback', 'none', 'with a lag: linearize about a measured damping, '
          "applied (the plant's applied_damping) or expected (the driver's "
          "expected_damping), instead of the lag model's estimate", True,
          choices=('none', 'applied', 'expected')),
    *LIFECYCLE_NODE,
)


DRIVER = (
    Param('model', 'half_car_dass_tires_mr', 'mechanism file with MR dampers (its inverse '
          'model and dampers)', True),
    Param('damper_names', None, 'damper order of the command and the currents; must equal '
          "the model's dampers", True, kind='string[]', derive=_model_list('dampers'),
          default_text="the model's dampers"),
    Param('rate_source', 'state', 'where the damper elongation rates come from: state (the '
          "plant's JointState, through the model's kinematics) or damper_rates (a "
          'Float64MultiArray a real suspension feeds, m/s)', True,
          choices=('state', 'damper_rates')),
    Param('control_period', 0.005, "the commands' period, s: the current is held for it (the "
          "observer's step)", True, 1e-4, 1.0),
    Param('compensate_lag', True, 'command the current that lands the coil on the wanted one '
          "at the period's end (else the wanted current itself)", False),
    Param('fail_safe', 'zero', 'current on a stale or invalid command: zero (the off-state, '
          'the softest) or fixed (fail_safe_current)', False, choices=('zero', 'fixed')),
    Param('fail_safe_current', 0.0, 'the current of fail_safe fixed, A (within [0, i_max])',
          False, 0.0, 1e3),
    Param('command_timeout', 0.1, 'wall time without a command after which the fail-safe '
          'current is published, s', False, 1e-3, 60.0),
    Param('state_qos', 'sensor_data', 'QoS of the state and rate subscriptions: sensor_data '
          '(a realtime plant) or reliable (a lockstep plant)', True,
          choices=('sensor_data', 'reliable')),
    *LIFECYCLE_NODE,
)

ESTIMATOR = (
    Param('model', 'half_car_dass', "mechanism file the estimator runs (the plant's)", True),
    Param('sensors', 'sensors', "the car's sensors, a sensors file (config name or path): "
          'their layout, rates and noise (the measurement model and its covariances)', True),
    Param('filter', 'ekf', "ekf (extended Kalman filter) or ukf (unscented, on filterpy's "
          'sigma points)', True, choices=('ekf', 'ukf')),
    Param('step', 0.001, "integrator step of the estimator's prediction, s (the plant's)",
          True, 1e-5, 0.1),
    Param('timing_mode', 'realtime', 'realtime (an estimate at each stamp of publish_on) '
          'or lockstep (an estimate at each external force stamp, from the readings of the '
          'periods before it: deterministic)', True, choices=('realtime', 'lockstep')),
    Param('publish_on', 'strut_travel', 'realtime: the sensor whose readings trigger an '
          "estimate at their stamps, or external_force: one at each force's stamp (the "
          "plant's state's, so the command answers the state) from every reading heard by "
          'then', True),
    Param('start_subscribers', None, 'lockstep: subscribers the estimate must have before the '
          'first is published (the controller, plus any recorder); 0: none', True, 0, 100,
          kind='integer', derive=lambda v: 1 if v['timing_mode'] == 'lockstep' else 0,
          default_text='1 in lockstep, 0 in realtime'),
    Param('accel_q', 1e-4, 'white accelerations on each independent coordinate, '
          '(m/s^2)^2/Hz', True, 0.0, 1e3),
    Param('road_class', 'C', 'ISO 8608 class of the road model (models with tires)', True,
          choices=tuple('ABCDEFGH')),
    Param('road_speed', 16.667, 'speed of the road model, m/s', True, 0.1, 100.0),
    Param('gate', 0.999, 'probability of the NIS gate (1: no gate)', True, 0.5, 1.0),
    Param('prior_sigma_q', 0.05, "the start's standard deviation on each independent "
          "coordinate, m or rad (about the model's initial state at rest); a start known "
          '(a lockstep run from rest) takes a small one, the first updates then keep the '
          'estimate where the velocities allow', True, 1e-9, 10.0),
    Param('prior_sigma_qdot', 0.5, "the start's standard deviation on each independent "
          'rate, m/s or rad/s', True, 1e-9, 100.0),
    Param('hold', 0.005, "ekf: how long the covariance's linearizations (A, each sensor's H) "
          'are reused, s; 0: afresh at every prediction and reading (the mean and each '
          'predicted reading are exact either way)', True, 0.0, 1.0),
    Param('sensor_timeout', 0.1, 'a sensor silent this long (by the stamps) stops the '
          'estimates, s', False, 1e-3, 60.0),
    Param('stuck_after', 20, 'identical readings in a row that make a noisy sensor stuck',
          False, 2, 1000000),
    Param('state_qos', 'sensor_data', 'QoS of the sensor inputs and the estimate: sensor_data '
          '(a realtime plant) or reliable (lockstep)', True,
          choices=('sensor_data', 'reliable')),
    *LIFECYCLE_NODE,
)


def kind_of(p):
    """Return the parameter's ROS type name: bool, integer, double, string, double[], ..."""
    if p.kind:
        return p.kind
    v = p.default
    if isinstance(v, bool):
        return 'bool'
    if isinstance(v, int):
        return 'integer'
    if isinstance(v, float):
        return 'double'
    if isinstance(v, list):
        return ('double' if isinstance(v[0], float) else 'string') + '[]'
    return 'string'


def as_value(value):
    """Return a value as the tables hold it: arrays (``array.array``, tuples) as lists."""
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        return list(value)
    return value


def default_of(p, values):
    """Return the default of ``p`` given the values of the parameters before it."""
    return p.derive(values) if p.derive is not None else p.default


def _check_number(p, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f'{p.name}: expected a number, got {value!r}'
    if math.isnan(value) or (math.isinf(value) and not (value > 0 and p.high == math.inf)):
        return f'{p.name}: must be finite, got {value!r}'
    if p.low is not None and value < p.low:
        return f'{p.name}: {value} is below {p.low}'
    if p.high is not None and value > p.high:
        return f'{p.name}: {value} is above {p.high}'
    return None


def check_value(p, value):
    """
    Reason why ``value`` is not acceptable for parameter ``p``, or None.

    Arrays come as lists, tuples or ``array.array`` (rclpy hands ``ros2 param set``'s
    ``double_array_value`` over as the latter); all are accepted.
    """
    value = as_value(value)
    kind = kind_of(p)
    if kind == 'bool':
        return None if isinstance(value, bool) else f'{p.name}: expected true or false'
    if kind == 'integer' and (isinstance(value, bool) or not isinstance(value, int)):
        return f'{p.name}: expected an integer, got {value!r}'
    if kind in ('integer', 'double'):
        return _check_number(p, value)
    if kind == 'string':
        if not isinstance(value, str):
            return f'{p.name}: expected a string'
        if p.choices and value not in p.choices:
            return f'{p.name}: expected one of {list(p.choices)}, got {value!r}'
        return None
    if not isinstance(value, list):
        return f'{p.name}: expected a list, got {type(value).__name__}'
    for v in value:
        if kind == 'string[]':
            if not isinstance(v, str):
                return f'{p.name}: expected strings'
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return f'{p.name}: expected finite numbers, got {v!r}'
    return None


def _per_damper(values, mech, name):
    arr = np.array([float(v) for v in values])
    if arr.size != len(mech.dampers):
        raise ConfigError('parameters', name, f'expected {len(mech.dampers)} values, one per '
                          f'damper {mech.dampers}, got {arr.size}')
    if np.any(arr < 0):
        raise ConfigError('parameters', name, 'damping must not be negative')
    return arr


def _bounds(mech, v):
    lo = _per_damper(v['u_min'], mech, 'u_min')
    hi = _per_damper(v['u_max'], mech, 'u_max')
    if np.any(lo > hi):
        raise ConfigError('parameters', 'u_min', f'{lo.tolist()} exceeds u_max {hi.tolist()}')
    for name, arr in (('u_min', lo), ('u_max', hi)):
        out = (arr < mech.u_min) | (arr > mech.u_max)
        if np.any(out):
            k = int(np.flatnonzero(out)[0])
            raise ConfigError('parameters', name, f'{arr[k]:g} N s/m for {mech.dampers[k]} is '
                              f"outside the model's damper bounds [{mech.u_min[k]:g}, "
                              f'{mech.u_max[k]:g}]')
    return lo, hi


def check_dampers(mech, names):
    """Refuse a damper_names list that does not equal the model's dampers."""
    names = list(names)
    if names != mech.dampers:
        unknown = [n for n in names if n not in mech.dampers]
        why = f'unknown damper(s) {unknown}' if unknown else 'wrong order or count'
        raise ConfigError('parameters', 'damper_names',
                          f'{why}: the model {mech.name} has {mech.dampers}')


def plant_settings(mech, v):
    """Bounds, passive and hold damping of the plant from parameter values ``v``."""
    check_dampers(mech, v['damper_names'])
    u_min, u_max = _bounds(mech, v)
    passive = np.clip(_per_damper(v['passive_damping'], mech, 'passive_damping'), u_min,
                      u_max)
    hold = _per_damper(v['hold_damping'], mech, 'hold_damping')
    return {'u_min': u_min, 'u_max': u_max, 'passive': passive, 'hold': hold,
            'hold_until': float(v['hold_until'])}


# the controller types each type-specific parameter acts on (the others ignore it)
APPLIES = {'q_state_names': ('lqr', 'clipped_lqr', 'mpc'),
           'q_weights': ('lqr', 'clipped_lqr', 'mpc'), 'r_weight': ('lqr', 'mpc'),
           'riccati': ('lqr',), 'horizon': ('lqr',), 'reference_hold': ('lqr', 'mpc'),
           'stroke_velocity_min': ('lqr', 'mpc'), 'passive_u': ('passive',),
           'skyhook_mode': ('skyhook',), 'c_sky': ('skyhook',), 'sh_add_alpha': ('sh_add',),
           'mpc_horizon_steps': ('mpc',), 'mpc_r_delta': ('mpc',)}


def inapplicable(names, values):
    """
    Reason why changing parameters ``names`` would do nothing under ``values``, or None.

    A parameter of another controller type, or ``horizon`` while ``riccati`` is not
    ``finite``: accepting it would report a change that does not happen.
    """
    kind = values['controller_type']
    for name in names:
        types = APPLIES.get(name)
        if types is not None and kind not in types:
            return (f'{name} acts on controller_type {" or ".join(types)} only (this '
                    f'controller runs {kind})')
        if name == 'horizon' and values['riccati'] != 'finite':
            return f"horizon acts with riccati finite only (riccati is {values['riccati']})"
    return None


def controller_spec(mech, v):
    """Translate values into a :func:`polode_ros.control.factory.build_controller` spec."""
    check_dampers(mech, v['damper_names'])
    names, weights = list(v['q_state_names']), [float(w) for w in v['q_weights']]
    if len(names) != len(weights):
        raise ConfigError('parameters', 'q_weights', f'{len(weights)} weights for '
                          f'{len(names)} q_state_names')
    lo, hi = _bounds(mech, v)
    window = [float(w) for w in v['window']]
    if len(window) != 2 or window[0] > window[1]:
        raise ConfigError('parameters', 'window', f'expected [t_on, t_off] with t_on <= t_off, '
                          f'got {window}')
    fallback = np.clip(_per_damper(v['fallback_damping'], mech, 'fallback_damping'), lo, hi)
    spec = {'type': v['controller_type'], 'window': window,
            'bounds': {d: [float(lo[k]), float(hi[k])] for k, d in enumerate(mech.dampers)},
            'fallback': dict(zip(mech.dampers, fallback.tolist())),
            'q_weights': dict(zip(names, weights)), 'r_weight': float(v['r_weight']),
            'riccati': v['riccati'], 'horizon': float(v['horizon']),
            'reference_hold': list(v['reference_hold']),
            'stroke_velocity_min': float(v['stroke_velocity_min']),
            'step_budget': float(v['step_budget']), 'u': v['passive_u'],
            'mode': v['skyhook_mode'], 'c_sky': float(v['c_sky']),
            'alpha': float(v['sh_add_alpha']), 'horizon_steps': int(v['mpc_horizon_steps']),
            'r_delta': float(v['mpc_r_delta']),
            'period': float(v['control_period'])} | actuator_spec(v)
    # the keys of its type (every type's parameters are declared on the node)
    from polode_ros.control.factory import KEYS, SHARED_KEYS
    keep = SHARED_KEYS + KEYS.get(spec['type'], ())
    return {k: value for k, value in spec.items() if k in keep}


def actuator_spec(v):
    """Return a controller spec's ``actuator`` entry from the lag parameters (ideal: empty)."""
    tau = float(v.get('actuator_time_constant', 0.0))
    if tau <= 0.0:
        if v.get('damping_feedback', 'none') != 'none' or v.get('lag_compensation'):
            raise ConfigError('parameters', 'actuator_time_constant', 'lag_compensation and '
                              'damping_feedback model a lag: set it > 0')
        return {}
    return {'actuator': {'time_constant': tau, 'period': float(v['control_period']),
                         'compensate': bool(v['lag_compensation'])}}


def resolve(table, given, source='parameters', prefix=''):
    """
    Values of every parameter of ``table``: ``given`` where set, else the (derived) default.

    Each value is checked; a bad one raises :class:`ConfigError` naming ``prefix`` + key.
    """
    values = dict(given)
    for p in table:
        if p.name in given:
            values[p.name] = as_value(given[p.name])
        else:
            try:
                values[p.name] = default_of(p, values)
            except (KeyError, ValueError, TypeError) as err:
                raise ConfigError(source, prefix + p.name, f'no default: {err}') from None
        reason = check_value(p, values[p.name])
        if reason:
            raise ConfigError(source, prefix + p.name, reason)
    return values


NODES = {'plant_sim': PLANT, 'controller': CONTROLLER, 'mr_damper_driver': DRIVER,
         'state_estimator': ESTIMATOR}
# parameters every rclpy node has, or that rclpy reads itself
STANDARD = ('use_sim_time', 'start_type_description_service')


def section_matches(key, fqn):
    """
    Whether a params-file section ``key`` applies to the node named ``fqn`` (rcl's rules).

    ``/**`` matches any namespace (or none), ``*`` one name token; a key without a leading
    slash is taken from the root namespace.
    """
    import re
    key = key if key.startswith('/') else '/' + key
    parts = []
    for token in key.strip('/').split('/'):
        parts.append('(/[^/]+)*' if token == '**' else
                     '/[^/]+' if token == '*' else '/' + re.escape(token))
    return re.fullmatch(''.join(parts), fqn) is not None


def sections_for(data, fqn):
    """Merge the ``ros__parameters`` of every section of ``data`` that applies to ``fqn``."""
    merged = {}
    for key, section in (data or {}).items():
        if isinstance(key, str) and section_matches(key, fqn):
            merged.update((section or {}).get('ros__parameters', {}) or {})
    return merged


def params_file_problems(data, fqn, table):
    """
    List what a params file sets that no polode node takes: unknown names, lost sections.

    ``fqn`` is this node's fully qualified name; a section matching either polode node in
    the same namespace is a matched one.  Returns a list of short phrases.
    """
    problems = []
    namespace = fqn.rsplit('/', 1)[0]
    names = {p.name for p in table} | set(STANDARD)
    for key in (data or {}):
        if not isinstance(key, str):
            continue
        if not any(section_matches(key, f'{namespace}/{n}') for n in NODES):
            problems.append(f'section {key!r} matches no polode node in '
                            f"{namespace or '/'}")
    unknown = sorted(set(sections_for(data, fqn)) - names)
    if unknown:
        problems.append(f'unknown parameter(s) for {fqn}: ' + ', '.join(unknown))
    return problems


def read_params_file(path, node, namespace=''):
    """Parameter values of ``node`` from a ``--params-file`` YAML, defaults filled in."""
    table = NODES[node]
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(path, '<file>', str(exc).splitlines()[0]) from None
    given = {k: v for k, v in sections_for(data, f'{namespace}/{node}').items()
             if k not in STANDARD}
    return resolve(table, given, path, f'{node}.ros__parameters.')


def markdown_table(table):
    """
    Write the docs' table of a node's parameters (type, default, range, read-only, text).

    Parameters
    ----------
    table : tuple of Param
        ``PLANT`` or ``CONTROLLER``.

    Returns
    -------
    str
        Markdown lines, header included.

    """
    def default(p):
        if p.derive is not None:
            return p.default_text
        if isinstance(p.default, list):
            return '[' + ', '.join(str(x) for x in p.default) + ']'
        return str(p.default)

    lines = ['| parameter | type | default | range / choices | read-only | description |',
             '|---|---|---|---|---|---|']
    for p in table:
        rng = ', '.join(p.choices) if p.choices else (
            f'[{p.low:g}, {p.high:g}]' if p.low is not None else '')
        ro = 'yes' if p.read_only else ''
        lines.append(f'| `{p.name}` | {kind_of(p)} | {default(p)} | {rng} | '
                     f'{ro} | {p.description} |')
    return '\n'.join(lines) + '\n'
