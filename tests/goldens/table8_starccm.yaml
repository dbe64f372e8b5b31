# auvmodel vehicle spec, schema 1.
# Frame: Fossen body axes (x forward, y starboard, z down) at frame.reference_point; SI units
#   (m, s, kg, N, rad).  Positive direction of a DOF = +x/+y/+z or right-handed rotation.
# Damping: positive D-matrix entries, tau_damp = -(D_L + D_Q|nu|) nu, per DOF:
#   linear [N s/m | N m s/rad], quadratic [N s^2/m^2 | N m s^2/rad^2].
#   SNAME derivatives are their negatives: X_u = -surge.linear, X_u|u| = -surge.quadratic;
#   Y_v, Y_v|v| (sway); Z_w, Z_w|w| (heave); K_p, K_p|p| (roll); M_q, M_q|q| (pitch);
#   N_r, N_r|r| (yaw).
# Margins: interval spanned by the sources; percent = max |source - nominal| / nominal.
auvmodel_spec: 1
vehicle: null
conventions:
  frame: Fossen body axes (x forward, y starboard, z down)
  damping: tau = -(D_L + D_Q|nu|) nu; positive D entries
  units: SI (m, s, kg, N, rad)
frame:
  reference_point:
    name: origin
    position: [0.0, 0.0, 0.0]
    assumed: true
    note: 'no reference point given: the origin of the inputs'
fluid: {rho: null, g: null}
damping:
  surge:
    nominal: {linear: 0.24062111801242322, quadratic: 25.75403726708074}
    units: {linear: N s/m, quadratic: N s^2/m^2}
    margin:
      linear:
        interval: [0.24062111801242322, 0.24062111801242322]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: [-0.2241837788983421, 0.7054260149231886]
        nominal_ci95_is: '95 % interval of the mean from the sources'' standard errors (valid only if
          they agree: see disagreement)'
        source_ci95: {starccm: [-0.2241837788983421, 0.7054260149231886]}
      quadratic:
        interval: [25.75403726708074, 25.75403726708074]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: [24.652344003951775, 26.855730530209705]
        nominal_ci95_is: '95 % interval of the mean from the sources'' standard errors (valid only if
          they agree: see disagreement)'
        source_ci95: {starccm: [24.652344003951775, 26.855730530209705]}
      spread: 'one source: spread not measured'
      speed_range: [0.0, 0.5]
      force_spread_percent: null
      force_band_at_max_speed: {min: 6.558819875776397, nominal: 6.558819875776397, max: 6.558819875776397}
      method_name: weighted
      method: nominal = weighted mean of the sources' symmetric fits (Yang et al. 2015); interval = span
        of the sources; percent = max |source - nominal| / nominal
      disagreement:
        statistic: Cochran's Q on predicted forces (Birge ratio, I^2)
        n_sources: 1
        flagged: null
        note: 'one source: spread not measured'
        floor_percent: 5.0
      rho_scaling: []
      n_sources: 1
    weights: {}
    sources:
      starccm:
        kind: cfd
        code: null
        rho: null
        model: both
        symmetric:
          linear: 0.24062111801242322
          quadratic: 25.75403726708074
          half_difference: [0.0, 0.0]
          speed_range: [0.0, 0.5]
          ci95: {linear: [-0.2241837788983421, 0.7054260149231886], quadratic: [24.652344003951775, 26.855730530209705]}
        directions:
          positive:
            model: both
            linear: {value: 0.24062111801242322, state: fitted, stderr: 0.14605270673037452, ci95: [-0.2241837788983421,
                0.7054260149231886]}
            quadratic: {value: 25.75403726708074, state: fitted, stderr: 0.34617811502423823, ci95: [
                24.652344003951775, 26.855730530209705]}
            rmse: 0.022939124136485044
            rms: 0.02051737636539469
            n_points: 5
            n_observations: 6
            p: 2
            speed_range: [0.0, 0.5]
            points:
            - {speed: 0.1, force: 0.273, residual: -0.008602484472049754, at: 'fixtures/ciscrea/tables/table7_starccm.csv:2'}
            - {speed: 0.2, force: 1.06, residual: -0.01828571428571424, at: 'fixtures/ciscrea/tables/table7_starccm.csv:3'}
            - {speed: 0.3, force: 2.39, residual: -4.968944099337236e-05, at: 'fixtures/ciscrea/tables/table7_starccm.csv:4'}
            - {speed: 0.4, force: 4.253, residual: 0.036105590062112114, at: 'fixtures/ciscrea/tables/table7_starccm.csv:5'}
            - {speed: 0.5, force: 6.539, residual: -0.01981987577639721, at: 'fixtures/ciscrea/tables/table7_starccm.csv:6'}
        conventions: {velocity: body, force: resisting, axes: FRD, moment_point: null, stated: []}
        inputs:
        - path: fixtures/ciscrea/tables/table7_starccm.csv
          sha256: 4f1a66bf52dc69da37eae245bdf023b55dcf6c373d4c05069b6b7297b90e9645
          read_as: plain-table
        options: {column: surge (N)}
        owner: fit-damping
  sway:
    nominal: {linear: 0.45117763975154646, quadratic: 48.389254658385106}
    units: {linear: N s/m, quadratic: N s^2/m^2}
    margin:
      linear:
        interval: [0.45117763975154646, 0.45117763975154646]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: [-0.7545191066652531, 1.656874386168346]
        nominal_ci95_is: '95 % interval of the mean from the sources'' standard errors (valid only if
          they agree: see disagreement)'
        source_ci95: {starccm: [-0.7545191066652531, 1.656874386168346]}
      quadratic:
        interval: [48.389254658385106, 48.389254658385106]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: [45.531479295577526, 51.247030021192685]
        nominal_ci95_is: '95 % interval of the mean from the sources'' standard errors (valid only if
          they agree: see disagreement)'
        source_ci95: {starccm: [45.531479295577526, 51.247030021192685]}
      spread: 'one source: spread not measured'
      speed_range: [0.0, 0.5]
      force_spread_percent: null
      force_band_at_max_speed: {min: 12.32290248447205, nominal: 12.32290248447205, max: 12.32290248447205}
      method_name: weighted
      method: nominal = weighted mean of the sources' symmetric fits (Yang et al. 2015); interval = span
        of the sources; percent = max |source - nominal| / nominal
      disagreement:
        statistic: Cochran's Q on predicted forces (Birge ratio, I^2)
        n_sources: 1
        flagged: null
        note: 'one source: spread not measured'
        floor_percent: 5.0
      rho_scaling: []
      n_sources: 1
    weights: {}
    sources:
      starccm:
        kind: cfd
        code: null
        rho: null
        model: both
        symmetric:
          linear: 0.45117763975154646
          quadratic: 48.389254658385106
          half_difference: [0.0, 0.0]
          speed_range: [0.0, 0.5]
          ci95: {linear: [-0.7545191066652531, 1.656874386168346], quadratic: [45.531479295577526, 51.247030021192685]}
        directions:
          positive:
            model: both
            linear: {value: 0.45117763975154646, state: fitted, stderr: 0.3788584726205819, ci95: [-0.7545191066652531,
                1.656874386168346]}
            quadratic: {value: 48.389254658385106, state: fitted, stderr: 0.8979807005896406, ci95: [
                45.531479295577526, 51.247030021192685]}
            rmse: 0.0595037348376321
            rms: 0.05322175840482712
            n_points: 5
            n_observations: 6
            p: 2
            speed_range: [0.0, 0.5]
            points:
            - {speed: 0.1, force: 0.5077, residual: -0.021310310559005785, at: 'fixtures/ciscrea/tables/table7_starccm.csv:2'}
            - {speed: 0.2, force: 2.011, residual: -0.014805714285713645, at: 'fixtures/ciscrea/tables/table7_starccm.csv:3'}
            - {speed: 0.3, force: 4.4531, residual: -0.0372862111801231, at: 'fixtures/ciscrea/tables/table7_starccm.csv:4'}
            - {speed: 0.4, force: 8.0222, residual: 0.0994481987577629, at: 'fixtures/ciscrea/tables/table7_starccm.csv:5'}
            - {speed: 0.5, force: 12.2759, residual: -0.04700248447204913, at: 'fixtures/ciscrea/tables/table7_starccm.csv:6'}
        conventions: {velocity: body, force: resisting, axes: FRD, moment_point: null, stated: []}
        inputs:
        - path: fixtures/ciscrea/tables/table7_starccm.csv
          sha256: 4f1a66bf52dc69da37eae245bdf023b55dcf6c373d4c05069b6b7297b90e9645
          read_as: plain-table
        options: {column: sway (N)}
        owner: fit-damping
  heave:
    nominal: {linear: 0.0, quadratic: 82.44231869254344}
    units: {linear: N s/m, quadratic: N s^2/m^2}
    margin:
      linear:
        interval: [0.0, 0.0]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: null
        nominal_ci95_is: 'not computed: no interval from data for starccm (a published fit or a dropped
          term)'
        source_ci95: {}
      quadratic:
        interval: [82.44231869254344, 82.44231869254344]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: null
        nominal_ci95: [81.30782337521563, 83.57681400987124]
        nominal_ci95_is: '95 % interval of the mean from the sources'' standard errors (valid only if
          they agree: see disagreement)'
        source_ci95: {starccm: [81.30782337521563, 83.57681400987124]}
      spread: 'one source: spread not measured'
      speed_range: [0.0, 0.5]
      force_spread_percent: null
      force_band_at_max_speed: {min: 20.61057967313586, nominal: 20.61057967313586, max: 20.61057967313586}
      method_name: weighted
      method: nominal = weighted mean of the sources' symmetric fits (Yang et al. 2015); interval = span
        of the sources; percent = max |source - nominal| / nominal
      disagreement:
        statistic: Cochran's Q on predicted forces (Birge ratio, I^2)
        n_sources: 1
        flagged: null
        note: 'one source: spread not measured'
        floor_percent: 5.0
      rho_scaling: []
      n_sources: 1
    weights: {}
    sources:
      starccm:
        kind: cfd
        code: null
        rho: null
        model: both
        symmetric:
          linear: 0.0
          quadratic: 82.44231869254344
          half_difference: [0.0, 0.0]
          speed_range: [0.0, 0.5]
          ci95: {linear: null, quadratic: [81.30782337521563, 83.57681400987124]}
        directions:
          positive:
            model: both
            linear: {value: 0.0, state: dropped, unconstrained: -0.4527633540372759}
            quadratic: {value: 82.44231869254344, state: fitted, stderr: 0.40861435192934814, ci95: [
                81.30782337521563, 83.57681400987124]}
            rmse: 0.11435363016257447
            rms: 0.11435363016257447
            n_points: 5
            n_observations: 6
            p: 1
            speed_range: [0.0, 0.5]
            points:
            - {speed: 0.1, force: 0.8393, residual: 0.014876813074565454, at: 'fixtures/ciscrea/tables/table7_starccm.csv:2'}
            - {speed: 0.2, force: 3.298, residual: 0.0003072522982616732, at: 'fixtures/ciscrea/tables/table7_starccm.csv:3'}
            - {speed: 0.3, force: 7.43, residual: 0.010191317671090161, at: 'fixtures/ciscrea/tables/table7_starccm.csv:4'}
            - {speed: 0.4, force: 12.974, residual: -0.21677099080695328, at: 'fixtures/ciscrea/tables/table7_starccm.csv:5'}
            - {speed: 0.5, force: 20.745, residual: 0.13442032686414151, at: 'fixtures/ciscrea/tables/table7_starccm.csv:6'}
        conventions: {velocity: body, force: resisting, axes: FRD, moment_point: null, stated: []}
        inputs:
        - path: fixtures/ciscrea/tables/table7_starccm.csv
          sha256: 4f1a66bf52dc69da37eae245bdf023b55dcf6c373d4c05069b6b7297b90e9645
          read_as: plain-table
        options: {column: heave (N)}
        owner: fit-damping
provenance:
  assumptions:
  - speed taken as the body's velocity (not stated)
  - force taken as resisting the motion, positive for positive speed (not stated)
  - CFD axes taken as Fossen body axes FRD (not stated)
  commands:
  - auvmodel fit-damping (golden)
tool: {name: auvmodel, version: GOLDEN}
