"""One frozen, spatially correlated turbulence field shared by every aircraft.

Pure physics (never imports jsbsim), one concept per module:

* :mod:`.milspec`     intensities and scale lengths from altitude, severity and
                      the 20 ft wind (MIL-F-8785C / MIL-HDBK-1797, as JSBSim's
                      own ``milspec``/``tustin`` models use them);
* :mod:`.spectra`     von Karman and Dryden spectra: 3-D energy spectrum, the
                      1-D MIL-spec PSDs and the correlation functions;
* :mod:`.design`      the nested periodic boxes (period, spacing, bands);
* :mod:`.field`       generation by Mann's (1998) spectral-tensor FFT method;
* :mod:`.sample`      compiled trilinear sampling and the paper's line
                      averaging (Dogan et al. 2005, Eqs. 25-27, 36-48) of the
                      field into an effective wind and effective rates;
* :mod:`.shared`      the object the step loop holds.
"""
