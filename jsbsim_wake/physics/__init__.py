"""Pure physics of the wake coupling: frames, geometry, vortex models, line
integrals, averaging.  Nothing in this package imports jsbsim.

Data flow of one evaluation (Dogan et al. 2005, Secs. III-V)::

    states --> filaments (geometry.effective_tips_b, frames)           Eqs. 2-18
           --> sample lines (geometry.sample_segments_b)               Eqs. 7-9, Fig. 7
           --> induced velocities, integrated exactly along each line  Eqs. 19-24, 28-35
               (line_integrals)
           --> averages, effective wind and gradients (averaging)      Eqs. 25-27, 36-43
           --> effective rates                                         Eqs. 44-48

``coupling`` ties these together for one receiver and any number of
generators (superposition).  ``turbulence`` is one frozen turbulence field
shared by the formation, averaged along the same lines by the same
``averaging`` code.
"""
