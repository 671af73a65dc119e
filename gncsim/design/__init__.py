"""Trajectory design and gain scheduling (``gncsim design``, paper section V).

One concept per module:

* :mod:`~gncsim.design.model`: the plant's physics in the plane of the rail, as casadi functions;
* :mod:`~gncsim.design.collocation`: the Hermite–Simpson transcription, eqs. (19)–(21), solved with IPOPT;
* :mod:`~gncsim.design.reference`: the open-loop 6-DOF flight (boundary condition and initial guess) and the
  reference trajectory between nodes;
* :mod:`~gncsim.design.linearise`: A, B, C, D about the reference by automatic differentiation;
* :mod:`~gncsim.design.reduction`: the reduced-order model (python-control ``minreal`` and ``balred``);
* :mod:`~gncsim.design.synthesis`: a gain per breakpoint (LQR or the user's function), poles and margins;
* :mod:`~gncsim.design.roll`: the roll axis per breakpoint (the fin panels' roll moment linearised) and its LQR;
* :mod:`~gncsim.design.pipeline`: the whole design from a rocket file, and its outputs.
"""
