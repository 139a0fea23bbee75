"""Acceptance tests of a motion platform (docs/acceptance.md).

* :mod:`.signals`: measurement methods on sampled data (harmonic fit on whole periods,
  frequency response, noise, transport delay, time to 63 %, hysteresis loop width);
* :mod:`.config`: the ``[acceptance]`` limits of a platform file (defaults: seed 000 §2.1);
* :mod:`.runs`: the coupled-platform runs the tests measure (faded sines, steps, acceleration
  steps and pulses, single-jack drive);
* :mod:`.suite`: the tests by name and :func:`run_suite`; :mod:`.compare`: the same suite on
  design variants (hydrostatic / conventional friction, asymmetric / symmetric valve).

Imports of the submodules are lazy: hydroservo.platform.geometry imports :mod:`.config`.
"""
