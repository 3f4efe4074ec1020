# Parameter sets of the MR damper element (polode_ros/mechanics/elements/mr_damper.py):
# the modified Bouc-Wen model, SI units.  Field terms (c0b, c1b, alpha_b) per volt of the
# source's current driver; a model entry maps amperes to those volts (volts_per_ampere)
# and scales the set to its bounds (scale: [s_passive, s_field], from
# python -m polode_ros.simulation.mr_scaling).
sets:
  spencer_1997:
    # B. F. Spencer Jr., S. J. Dyke, M. K. Sain, J. D. Carlson, "Phenomenological model
    # for magnetorheological dampers", J. Eng. Mech. 123(3) (1997) 230-238, the identified
    # parameters of its table (a Lord prototype damper, 0-2.25 V): c0a 21.0 N s/cm,
    # c0b 3.50 N s/(cm V), k0 46.9 N/cm, c1a 283 N s/cm, c1b 2.95 N s/(cm V),
    # alpha_a 140 N/cm, alpha_b 695 N/(cm V), gamma = beta = 363 cm^-2, A 301, n 2,
    # eta 190 1/s (here the element's own time_constant), k1 5.00 N/cm, x0 14.3 cm (the
    # accumulator: left to the strut spring).
    source: Spencer et al. 1997, J. Eng. Mech. 123(3) 230-238
    volts_max: 2.25
    c0a: 2100.0          # N s/m
    c0b: 350.0           # N s/(m V)
    c1a: 28300.0         # N s/m
    c1b: 295.0           # N s/(m V)
    k0: 4690.0           # N/m
    alpha_a: 14000.0     # N/m
    alpha_b: 69500.0     # N/(m V)
    gamma: 3.63e+6       # 1/m^2
    beta: 3.63e+6        # 1/m^2
    A: 301.0
