"""Packaging beyond what pyproject.toml can say: the aircraft folder.

The project's JSBSim models live in ``aircraft/`` at the top level of the
repository (the layout JSBSim expects: ``aircraft/<name>/<name>.xml``).  A
wheel installs them as package data of ``jsbsim_wake.aircraft``, i.e. in
``site-packages/jsbsim_wake/aircraft/``, where
:func:`jsbsim_wake.jsbsim_io.loader.project_aircraft_dir` finds them; an
editable install maps the same package onto the checkout's folder.
"""

from setuptools import find_packages, setup

AIRCRAFT_PACKAGE = "jsbsim_wake.aircraft"

setup(
    packages=find_packages(include=["jsbsim_wake", "jsbsim_wake.*"]) + [AIRCRAFT_PACKAGE],
    package_dir={AIRCRAFT_PACKAGE: "aircraft"},
    package_data={
        "jsbsim_wake": ["py.typed", "examples/*.json", "scenarios/*.toml", "sweeps/*.toml", "schemas/*.json",
                        "control/gains/*.toml", "layouts/*.json"],
        AIRCRAFT_PACKAGE: ["**/*.xml", "**/*.md"],
    },
)
