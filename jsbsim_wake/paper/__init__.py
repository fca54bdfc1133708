"""The paper's wind-tunnel comparison (Dogan et al. 2005, Sec. VI and Appendix).

* :mod:`.aircraft` - the Appendix data: geometry, tunnel conditions,
  aerodynamic derivatives, and the leader/trail pair of Sec. VI.B;
* :mod:`.buildup`  - the aerodynamic build-up of Eqs. 58-63;
* :mod:`.tunnel`   - the static tunnel model (Eqs. 64-66), the cases of
  Table 1 and the incremental coefficients against spacing;
* :mod:`.analytic` - the analytic check of Sec. VI.A;
* :mod:`.results`  - every sweep of Figs. 10-17 in one bundle;
* :mod:`.tables`, :mod:`.figures` - CSV and PNG output of that bundle;
* :mod:`.reproduce` - the work of ``jsbsim-wake paper``.
"""
