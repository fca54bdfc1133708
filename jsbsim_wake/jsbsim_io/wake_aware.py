"""Make any JSBSim aircraft wake-aware by rewriting its aerodynamics XML.

JSBSim 1.3.3 ties the turbulence rates read-only, so the wake's effective air
rates (p_eff, q_eff, r_eff; paper Eqs. 44-48) must reach the receiver's own
aerodynamics.  The rule is that of JSBSim's turbulence, p_aero = p - p_eff.

The transformation, applied to the parsed model (:func:`make_wake_aware`):

1. An ``<aerodynamics file="...">`` include is inlined, so that its rate
   terms can be rewritten too.
2. At the top of ``<aerodynamics>`` it declares the writable inputs
   ``wake/{p,q,r}-eff-rad_sec`` (``<property value="0">``) and adds the
   pre-functions ``wake/{p,q,r}-aero-rad_sec = <source> - wake/{p,q,r}-eff-rad_sec``.
   Pre-functions run before the axis functions of the same step, so there is
   no lag.
3. Every rate reference in ``<aerodynamics>`` (``<property>``, ``<p>`` and
   table ``<independentVar>``) is pointed at the pre-function.
4. A function defined outside ``<aerodynamics>`` (main file or an included
   ``<system file=...>``) that the aerodynamics uses and that depends on a rate
   is cloned as ``wake/fn/<name>`` into the pre-functions, rewritten, and the
   aerodynamics is pointed at the clone.  (The clone runs in the aerodynamics
   step; the original ran one model earlier, in Systems, so such a model
   matches its stock self only to within that scheduling difference.)

Sources.  A model's rate terms use either the air-relative
``velocities/X-aero-rad_sec`` (c172x, f16, 737, ...) or the inertial body
rate ``velocities/X-rad_sec`` (pa28).  The wake enters both the same way, as
an air rate subtracted from what the model author chose: for an axis whose
terms use only the inertial rate, ``wake/X-aero-rad_sec`` is built from the
inertial rate, which keeps the model's own semantics (it ignores JSBSim's
turbulence rates, as the stock model does) and makes a zero wake
bit-identical to the stock model.  An axis that mixes both gets a second
pre-function, ``wake/X-inertial-aero-rad_sec``, for its inertial terms.

A model that already carries the three pre-functions (the project's
``paper_uav``) is recognised and left unchanged.
"""

from __future__ import annotations

import copy
import enum
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from jsbsim_wake.errors import ModelError

AXES: tuple[str, ...] = ("p", "q", "r")
#: Element tags whose text is a property name inside a JSBSim function.
_PROPERTY_TAGS = frozenset({"property", "p", "independentVar"})


class RateSource(enum.Enum):
    """Which JSBSim body rate a model's rate term reads."""

    AERO = "aero"          #: velocities/X-aero-rad_sec (relative to the air)
    INERTIAL = "inertial"  #: velocities/X-rad_sec (body rate)

    def property_name(self, axis: str) -> str:
        """The JSBSim property of this source for ``axis`` in ``p, q, r``."""
        infix = "-aero" if self is RateSource.AERO else ""
        return f"velocities/{axis}{infix}-rad_sec"


def wake_eff_name(axis: str) -> str:
    """Writable input of the wake's effective air rate, rad/s, body axis."""
    return f"wake/{axis}-eff-rad_sec"


def wake_aero_name(axis: str) -> str:
    """Pre-function: the rate the aerodynamics sees, rad/s, body axis."""
    return f"wake/{axis}-aero-rad_sec"


def _wake_inertial_name(axis: str) -> str:
    return f"wake/{axis}-inertial-aero-rad_sec"


_RATE_PROPS: dict[str, tuple[str, RateSource]] = {
    src.property_name(a): (a, src) for a in AXES for src in RateSource
}


@dataclass(frozen=True)
class RateRewrite:
    """One rate reference that was re-pointed."""

    file: str      #: file it came from (relative to the model folder)
    context: str   #: enclosing function name or axis
    old: str       #: property it read
    new: str       #: property it reads now


@dataclass(frozen=True)
class WakeReport:
    """What :func:`make_wake_aware` did to one model."""

    model: str
    already_wake_aware: bool
    sources: dict[str, RateSource]          #: per axis, source of wake/X-aero-rad_sec
    rewrites: tuple[RateRewrite, ...] = ()
    cloned_functions: tuple[str, ...] = ()   #: outside functions cloned as wake/fn/...
    inlined_files: tuple[str, ...] = ()

    def summary(self) -> str:
        """One line for a log."""
        if self.already_wake_aware:
            return f"{self.model}: natively wake-aware, unchanged"
        src = ", ".join(f"{a}:{s.value}" for a, s in self.sources.items())
        extra = f", {len(self.cloned_functions)} cloned function(s)" if self.cloned_functions else ""
        return f"{self.model}: {len(self.rewrites)} rate reference(s) rewritten ({src}){extra}"


def _prop_text(el: ET.Element) -> tuple[str, str] | None:
    """(sign, name) of a property-reference element, or None."""
    if el.tag not in _PROPERTY_TAGS or el.text is None:
        return None
    text = el.text.strip()
    sign = "-" if text.startswith("-") else ""
    return sign, text[len(sign):].strip()


def _iter_with_context(el: ET.Element, context: str) -> Iterator[tuple[ET.Element, str]]:
    """Every descendant with the name of its nearest enclosing function/axis."""
    for child in el:
        ctx = context
        if child.tag in ("function", "axis") and child.get("name"):
            ctx = child.get("name", context)
        yield child, ctx
        yield from _iter_with_context(child, ctx)


def _referenced_names(el: ET.Element) -> set[str]:
    names = set()
    for sub in el.iter():
        pt = _prop_text(sub)
        if pt is not None:
            names.add(pt[1])
    return names


def _pre_function(name: str, minuend: str, subtrahend: str) -> ET.Element:
    fn = ET.Element("function", {"name": name})
    ET.SubElement(fn, "description").text = (
        f"Rate seen by the aerodynamics: {minuend} minus the wake's effective air rate")
    diff = ET.SubElement(fn, "difference")
    ET.SubElement(diff, "property").text = minuend
    ET.SubElement(diff, "property").text = subtrahend
    return fn


def is_natively_wake_aware(aero: ET.Element) -> bool:
    """True when ``<aerodynamics>`` already defines all three pre-functions."""
    names = {f.get("name") for f in aero.findall("function")}
    declared = {_prop_text(p)[1] for p in aero.findall("property") if _prop_text(p)}
    have = [wake_aero_name(a) in names for a in AXES]
    if any(have) and not all(have):
        raise ModelError("aerodynamics defines only some of wake/{p,q,r}-aero-rad_sec")
    if all(have) and not all(wake_eff_name(a) in declared for a in AXES):
        raise ModelError("aerodynamics defines wake/*-aero-rad_sec but does not declare "
                         "the inputs wake/*-eff-rad_sec")
    return all(have)


#: Resolves a ``file=`` include (relative name) to a parsed root and its label.
Resolver = Callable[[str, str], tuple[ET.Element, str] | None]


@dataclass
class _Outside:
    """Functions defined outside <aerodynamics>: name -> (element, file label)."""

    functions: dict[str, tuple[ET.Element, str]] = field(default_factory=dict)


def _collect_outside_functions(root: ET.Element, aero: ET.Element, main_label: str,
                               resolve: Resolver | None) -> _Outside:
    out = _Outside()
    aero_ids = {id(e) for e in aero.iter()}

    def add_from(el: ET.Element, label: str) -> None:
        for fn in el.iter("function"):
            if id(fn) not in aero_ids and fn.get("name"):
                out.functions.setdefault(fn.get("name", ""), (fn, label))

    add_from(root, main_label)
    if resolve is not None:
        for tag in ("system", "autopilot", "flight_control"):
            for inc in root.findall(tag):
                if inc.get("file"):
                    found = resolve(inc.get("file", ""), "systems")
                    if found is not None:
                        add_from(found[0], found[1])
    return out


def make_wake_aware(root: ET.Element, model: str, main_label: str,
                    resolve: Resolver | None = None) -> WakeReport:
    """Transform a parsed model (``<fdm_config>`` root) in place; return the report.

    ``resolve(file_attr, kind)`` returns the parsed root of an included file
    (``kind`` is ``"aerodynamics"`` or ``"systems"``) and a label for the
    report, or ``None`` when it cannot be found.  Raises :class:`ModelError`
    when the model has no ``<aerodynamics>`` or an include cannot be read.
    """
    aero = root.find("aerodynamics")
    if aero is None:
        raise ModelError(f"aircraft {model!r}: no <aerodynamics> element")
    inlined: list[str] = []
    aero_label = main_label
    if aero.get("file"):
        found = resolve(aero.get("file", ""), "aerodynamics") if resolve else None
        if found is None or found[0].tag != "aerodynamics":
            raise ModelError(f"aircraft {model!r}: cannot inline <aerodynamics "
                             f"file={aero.get('file')!r}>")
        new_aero, aero_label = found
        idx = list(root).index(aero)
        root.remove(aero)
        root.insert(idx, new_aero)
        aero = new_aero
        inlined.append(aero_label)

    native = is_natively_wake_aware(aero)
    prefn_ids = set()
    if native:
        for fn in aero.findall("function"):
            if fn.get("name") in {wake_aero_name(a) for a in AXES}:
                prefn_ids.update(id(e) for e in fn.iter())

    # Which sources does each axis use (outside the wake's own pre-functions)?
    outside = _collect_outside_functions(root, aero, main_label, resolve)
    refs: list[tuple[ET.Element, str, str, str]] = []   # element, context, file, name
    for el, ctx in _iter_with_context(aero, "aerodynamics"):
        pt = _prop_text(el)
        if pt is not None and id(el) not in prefn_ids:
            refs.append((el, ctx, aero_label, pt[1]))

    rate_dependent: dict[str, bool] = {}

    def depends_on_rate(name: str, stack: frozenset[str] = frozenset()) -> bool:
        if name in _RATE_PROPS:
            return True
        if name not in outside.functions or name in stack:
            return False
        if name not in rate_dependent:
            body = outside.functions[name][0]
            rate_dependent[name] = any(depends_on_rate(n, stack | {name})
                                       for n in _referenced_names(body))
        return rate_dependent[name]

    to_clone: list[str] = []

    def want_clone(name: str) -> None:
        if name in to_clone or name in _RATE_PROPS or not depends_on_rate(name):
            return
        for n in _referenced_names(outside.functions[name][0]):
            want_clone(n)
        to_clone.append(name)   # dependencies first, so clones evaluate in order

    for _, _, _, name in refs:
        want_clone(name)

    used: dict[str, set[RateSource]] = {a: set() for a in AXES}
    for _, _, _, name in refs:
        if name in _RATE_PROPS:
            a, s = _RATE_PROPS[name]
            used[a].add(s)
    clones: dict[str, ET.Element] = {}
    for name in to_clone:
        clone = copy.deepcopy(outside.functions[name][0])
        clone.set("name", f"wake/fn/{name}")
        clones[name] = clone
        for el, ctx in _iter_with_context(clone, f"wake/fn/{name}"):
            pt = _prop_text(el)
            if pt is not None:
                refs.append((el, ctx, outside.functions[name][1], pt[1]))
                if pt[1] in _RATE_PROPS:
                    a, s = _RATE_PROPS[pt[1]]
                    used[a].add(s)

    sources = {a: (RateSource.INERTIAL if used[a] == {RateSource.INERTIAL}
                   else RateSource.AERO) for a in AXES}
    if native:
        for fn in aero.findall("function"):
            for a in AXES:
                if fn.get("name") == wake_aero_name(a):
                    names = _referenced_names(fn)
                    if RateSource.INERTIAL.property_name(a) in names:
                        sources[a] = RateSource.INERTIAL

    def target(name: str) -> str:
        a, s = _RATE_PROPS[name]
        if s is sources[a]:
            return wake_aero_name(a)
        return _wake_inertial_name(a)

    rewrites: list[RateRewrite] = []
    for el, ctx, label, name in refs:
        new = None
        if name in _RATE_PROPS:
            new = target(name)
        elif name in clones:
            new = f"wake/fn/{name}"
        if new is not None:
            sign = _prop_text(el)[0]   # type: ignore[index]
            el.text = f"{sign}{new}"
            rewrites.append(RateRewrite(label, ctx, name, new))

    if native and not rewrites:
        return WakeReport(model, True, sources, inlined_files=tuple(inlined))

    head: list[ET.Element] = []
    if not native:
        for a in AXES:
            decl = ET.Element("property", {"value": "0"})
            decl.text = wake_eff_name(a)
            head.append(decl)
        for a in AXES:
            head.append(_pre_function(wake_aero_name(a), sources[a].property_name(a),
                                      wake_eff_name(a)))
    for a in AXES:
        if RateSource.INERTIAL in used[a] and sources[a] is RateSource.AERO:
            head.append(_pre_function(_wake_inertial_name(a),
                                      RateSource.INERTIAL.property_name(a), wake_eff_name(a)))
    head.extend(clones[n] for n in to_clone)
    insert_at = 0
    if native:   # after the model's own declarations and pre-functions
        insert_at = max(i for i, c in enumerate(aero)
                        if c.get("name") in {wake_aero_name(a) for a in AXES}) + 1
    for i, el in enumerate(head):
        el.tail = "\n    "
        aero.insert(insert_at + i, el)
    return WakeReport(model, False, sources, tuple(rewrites), tuple(to_clone), tuple(inlined))


