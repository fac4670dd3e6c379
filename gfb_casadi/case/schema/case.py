"""Schema of a whole case file, and the validated case object."""
from __future__ import annotations

from dataclasses import dataclass, field

from . import key
from .rotor import RotorSpec


@dataclass(frozen=True)
class Case:
    """A case file: SI units throughout (m, kg, s, N, Pa, rad, rad/s). A key not listed
    here is an error (with the nearest valid key suggested); so is a missing required
    key, a wrong type or a value out of range. Every error names its YAML path and line,
    e.g. `rotor.shaft[2].outer_diameter: must be > 0, got -0.01 (line 9)`."""
    name: str = key("name", doc="case name: letters, digits, `_ - .`; names the result "
                    "file `<name>.h5`")
    rotor: RotorSpec | None = key("block", None, doc="the rotor; absent for a "
                                  "bearing-alone case", spec=RotorSpec, default_doc="none")
    bearings: tuple = key("bearings", (), doc="bearings (linear or foil)", nonempty=False)
    analyses: tuple = key("analyses", doc="analyses, run in this order")
    text: str = field(default="", repr=False, compare=False)      # the YAML text
    source: str = field(default="<string>", repr=False, compare=False)

    @classmethod
    def on_field(cls, name, value, env):
        if name == "bearings":
            env.bearings = value

    def bearing(self, name: str):
        for b in self.bearings:
            if b.name == name:
                return b
        raise KeyError(name)

    def analysis(self, name: str):
        for a in self.analyses:
            if a.name == name:
                return a
        raise KeyError(name)
