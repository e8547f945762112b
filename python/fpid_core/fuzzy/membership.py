"""The membership-function types, registered once: what every reader, writer and the C generator know of them.

The C++ core has the same list (``FPID_MF_TYPES`` in cpp/include/fpid/fuzzy/membership.hpp) with each type's
evaluation and checks; this table holds what the Python side needs beside it: the parameter signature shown in
messages, and each file format's own spelling of the type (its class or keyword and parameter order). A new
type is one row here and one line there; the formats and ``fpid export-c`` then take it or refuse it by name.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MFKind:
    """One membership-function type.

    Attributes
    ----------
    name : str
        fpid's name (MATLAB's where MATLAB has the type), as ``MembershipFunction.type`` and ``.fis`` files
        spell it.
    signature : str
        The parameters in fpid's order, as messages show them (``"[sigma c]"``).
    count : int or None
        How many parameters it takes; None when that varies (pwlmf: an even number >= 4; linear: one per
        input and one).
    output_term : bool
        A Sugeno output term (a value, not a fuzzy set).
    fuzzylite : str or None
        fuzzylite's class (FLL, and FCL as fuzzylite writes it), None when fuzzylite has none of that form.
    fuzzylite_order : tuple of int or None
        fpid parameter k is fuzzylite parameter ``fuzzylite_order[k]``; None: the same order, any count.
    jfuzzylogic : str or None
        jFuzzyLogic's FCL shape keyword (read only), with ``jfuzzylogic_order`` as ``fuzzylite_order``, where
        jFuzzyLogic's formula is fpid's (its DSIGM is max(s1 - s2, 0), fpid's dsigmf |s1 - s2|: the FCL reader
        takes only the parameters where the two agree; its COSINE takes a half width, not a permutation, and is
        read in fuzzy/fcl.py).
    c_helpers : tuple of str or None
        The exact C form (``fpid export-c``): the helper sections of codegen/templates/membership.c.in this
        type's own section calls; None when the exact C form has no such type.
    fis : bool
        A ``.fis`` file holds it: MATLAB's types, and fpid's pwlmf (which fpid has always written there);
        fuzzylite's own shapes are refused by the ``.fis`` writer, naming the set.
    """

    name: str
    signature: str
    count: int | None
    output_term: bool = False
    fuzzylite: str | None = None
    fuzzylite_order: tuple[int, ...] | None = None
    jfuzzylogic: str | None = None
    jfuzzylogic_order: tuple[int, ...] | None = None
    c_helpers: tuple[str, ...] | None = ()
    fis: bool = True


_KINDS = (
    MFKind("gaussmf", "[sigma c]", 2, fuzzylite="Gaussian", fuzzylite_order=(1, 0), jfuzzylogic="gauss",
           jfuzzylogic_order=(1, 0), c_helpers=("gauss",)),
    MFKind("gauss2mf", "[sigma1 c1 sigma2 c2]", 4, fuzzylite="GaussianProduct", fuzzylite_order=(1, 0, 3, 2),
           jfuzzylogic="gauss2", jfuzzylogic_order=(1, 0, 3, 2), c_helpers=("gauss",)),
    MFKind("trimf", "[a b c]", 3, fuzzylite="Triangle", fuzzylite_order=(0, 1, 2), jfuzzylogic="trian",
           jfuzzylogic_order=(0, 1, 2)),
    MFKind("trapmf", "[a b c d]", 4, fuzzylite="Trapezoid", fuzzylite_order=(0, 1, 2, 3), jfuzzylogic="trape",
           jfuzzylogic_order=(0, 1, 2, 3)),
    MFKind("gbellmf", "[a b c]", 3, fuzzylite="Bell", fuzzylite_order=(1, 2, 0), jfuzzylogic="gbell",
           jfuzzylogic_order=(0, 1, 2)),
    MFKind("sigmf", "[a c]", 2, fuzzylite="Sigmoid", fuzzylite_order=(1, 0), jfuzzylogic="sigm",
           jfuzzylogic_order=(0, 1), c_helpers=("sigmoid",)),
    MFKind("dsigmf", "[a1 c1 a2 c2]", 4, fuzzylite="SigmoidDifference", fuzzylite_order=(1, 0, 2, 3),
           jfuzzylogic="dsigm", jfuzzylogic_order=(0, 1, 2, 3), c_helpers=("sigmoid",)),
    MFKind("psigmf", "[a1 c1 a2 c2]", 4, fuzzylite="SigmoidProduct", fuzzylite_order=(1, 0, 2, 3),
           c_helpers=("sigmoid",)),
    MFKind("smf", "[a b]", 2, fuzzylite="SShape", fuzzylite_order=(0, 1)),
    MFKind("zmf", "[a b]", 2, fuzzylite="ZShape", fuzzylite_order=(0, 1)),
    MFKind("pimf", "[a b c d]", 4, fuzzylite="PiShape", fuzzylite_order=(0, 1, 2, 3), c_helpers=("smf", "zmf")),
    MFKind("pwlmf", "[x1 mu1 x2 mu2 ...]", None, fuzzylite="Discrete", c_helpers=None),
    MFKind("constant", "[k]", 1, output_term=True, fuzzylite="Constant", fuzzylite_order=(0,)),
    MFKind("linear", "[p1 .. pm k]", None, output_term=True, fuzzylite="Linear"),
    MFKind("functionmf", "(a formula)", 0, fuzzylite="Function", c_helpers=None, fis=False),
    MFKind("concavemf", "[i e]", 2, fuzzylite="Concave", fuzzylite_order=(0, 1), c_helpers=None, fis=False),
    MFKind("cosinemf", "[c w]", 2, fuzzylite="Cosine", fuzzylite_order=(0, 1), c_helpers=None, fis=False),
    MFKind("spikemf", "[c w]", 2, fuzzylite="Spike", fuzzylite_order=(0, 1), c_helpers=None, fis=False),
    MFKind("binarymf", "[s d]", 2, fuzzylite="Binary", fuzzylite_order=(0, 1), c_helpers=None, fis=False),
)
#: Every type by its fpid name, in the core's order.
MF_KINDS: dict[str, MFKind] = {k.name: k for k in _KINDS}
MF_TYPES = tuple(MF_KINDS)
#: The Sugeno output terms.
OUTPUT_TERMS = tuple(k.name for k in _KINDS if k.output_term)


def by_column(column: str) -> dict[str, tuple[str, tuple[int, ...] | None]]:
    """A format's spelling -> (fpid type, parameter order), for the types that have one in ``column``
    (``"fuzzylite"`` or ``"jfuzzylogic"``)."""
    return {getattr(k, column): (k.name, getattr(k, column + "_order")) for k in _KINDS if getattr(k, column)}
