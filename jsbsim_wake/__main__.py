from jsbsim_wake.cli import entry

entry()
