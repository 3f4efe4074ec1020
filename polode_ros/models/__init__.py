# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The paper's models: where their configuration files live and how to load them by name."""

import os

from polode_ros.errors import ConfigError

PACKAGE = 'polode_ros'


def config_dirs():
    """
    Folders searched for configuration files, in order.

    ``$POLODE_ROS_CONFIG``; the ``config/`` folder of a source checkout; a wheel's, inside
    the package (``polode_ros/share/config``, found through ``importlib.resources``); the
    installed ``share/polode_ros/config`` of a colcon workspace (through the ament index).
    """
    from importlib.resources import files
    dirs = []
    env = os.environ.get('POLODE_ROS_CONFIG')
    if env:
        dirs.append(env)
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    dirs.append(os.path.join(here, 'config'))
    dirs.append(str(files(PACKAGE) / 'share' / 'config'))
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(os.path.join(get_package_share_directory(PACKAGE), 'config'))
    except Exception:   # noqa: BLE001 - no ament index: not installed with colcon
        pass
    return [d for d in dirs if os.path.isdir(d)]


def resolve_config(name, relative_to=None):
    """
    Path of a configuration file given as a path or as a name in the config folders.

    Parameters
    ----------
    name : str
        ``half_car_dass.yaml``, ``half_car_dass`` or a path.
    relative_to : str, optional
        A file whose folder is searched first (a scenario naming its model).

    """
    name = os.fspath(name)
    candidates = [name]
    if relative_to:
        candidates.append(os.path.join(os.path.dirname(os.path.abspath(relative_to)), name))
    for d in config_dirs():
        candidates.append(os.path.join(d, name))
        candidates.append(os.path.join(d, name + '.yaml'))
    for c in candidates:
        if os.path.isfile(c):
            return c
    raise ConfigError(name, '<file>', 'no such file (looked in the config folders: '
                      + ', '.join(config_dirs()) + ')')


def read_config(name, required=(), optional=None):
    """
    Read a configuration file (a study, a track) given as a name or a path.

    Returns (path, mapping); an unreadable or malformed file, one that is not a mapping or
    one without a ``required`` key raises :class:`ConfigError` naming the file and the key,
    and so does, when ``optional`` is given, a key neither required nor optional.
    """
    from polode_ros import yaml_loader
    import yaml
    path = resolve_config(name)
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except OSError as exc:
        raise ConfigError(path, '<file>', exc.strerror or str(exc)) from None
    except yaml.YAMLError as exc:
        raise ConfigError(path, '<yaml>', 'malformed YAML: ' + str(exc).splitlines()[0]) \
            from None
    if not isinstance(data, dict):
        raise ConfigError(path, '<file>', 'expected a mapping')
    for key in required:
        if key not in data:
            raise ConfigError(path, key, 'missing')
    if optional is not None:
        keys = tuple(required) + tuple(optional)
        unknown = sorted(set(data) - set(keys))
        if unknown:
            raise ConfigError(path, unknown[0], 'not a key of this file (its keys: '
                              f"{', '.join(keys)})")
    return path, data


def load_model(name):
    """Load a mechanism by path or by name (``half_car_dass``, ``half_car_mdss``, ...)."""
    from polode_ros.mechanics.mechanism import load_mechanism
    return load_mechanism(resolve_config(name), search=config_dirs())


def load_body3d(name):
    """Load a 3D body model (:mod:`polode_ros.mechanics.spatial`) by config name or path."""
    from polode_ros.mechanics.spatial.spatial_model import parse_body
    path, data = read_config(name, ('body',))
    return parse_body(data, path)


def load_variant(name, damper_fields=None, suffix='variant', mass_scale=1.0, mount_b=None,
                 body=None):
    """
    Load a model changed as a sweep or a study asks, named ``NAME_suffix``.

    ``damper_fields`` update every damper entry (``{type: lagged_damper, time_constant:
    0.01}`` puts each tunable damper behind a 10 ms lag); ``mass_scale`` scales the mass and
    inertia of ``body`` (the model's ``diagnostics_body``, the car body, by default);
    ``mount_b`` = (x, y) moves the top mounts B_L to (x, y) and B_R to (-x, y).  Preloads
    marked ``auto`` are resolved again for the changed model.
    """
    from polode_ros.mechanics.mechanism import Mechanism, resolve_preloads
    from polode_ros.mechanics.spec import model_data, parse_mechanism
    path = resolve_config(name)
    data = dict(model_data(path))
    data['name'] = f"{data.get('name', name)}_{suffix}"
    if damper_fields:
        data['dampers'] = [dict(d, **damper_fields) for d in data.get('dampers') or []]
    if mass_scale != 1.0:
        key = body or data.get('diagnostics_body')
        bodies = dict(data.get('bodies') or {})
        if key not in bodies:
            raise ConfigError(path, 'bodies', f'no body {key!r} to scale')
        entry = dict(bodies[key])
        entry['mass'] = float(entry['mass']) * mass_scale
        entry['inertia'] = float(entry['inertia']) * mass_scale
        bodies[key] = entry
        data['bodies'] = bodies
    if mount_b is not None:
        points = dict(data.get('points') or {})
        if 'B_L' not in points or 'B_R' not in points:
            raise ConfigError(path, 'points', 'no top mounts B_L and B_R to move')
        x, y = (float(v) for v in mount_b)
        points['B_L'] = dict(points['B_L'], at=[x, y])
        points['B_R'] = dict(points['B_R'], at=[-x, y])
        data['points'] = points
    return resolve_preloads(Mechanism(parse_mechanism(data, path)), source=path,
                            search=config_dirs())
