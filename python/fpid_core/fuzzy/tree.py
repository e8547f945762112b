"""FIS trees (MATLAB's ``fistree``): named fuzzy systems wired output-to-input, evaluated in one core call.

A :class:`FISTree` holds member :class:`~fpid_core.fuzzy.FIS` objects (or interval type-2
:class:`~fpid_core.fuzzy.Type2FIS`, which fit and the C export refuse), each named by its ``name``, and
connections ``("member/output", "member/input")``. Its inputs are the member inputs no connection feeds, member by
member in the order given and each member's in its own order, named ``"member/input"``; its outputs are the member
outputs no connection reads, in the same order, unless ``outputs`` lists them (an output that feeds another member
may be listed too: an intermediate result). The members run in the order of their dependencies. The file form is
:func:`read_fistree` / :func:`write_fistree` (docs/fis_trees.md).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .. import _core
from .compiled import engine_of
from .fis import FIS, evaluate_rows, sampling_key
from .type2 import Type2FIS

__all__ = ["FISTree"]


def split_port(text: Any, where: str) -> tuple[str, str]:
    """``"member/variable"`` as ``(member, variable)``; ValueError naming ``where`` when it is not of that form."""
    if not isinstance(text, str) or "/" not in text:
        raise ValueError(f"{where}: {text!r} is not of the form 'member/variable'")
    member, variable = text.split("/", 1)
    if not member or not variable:
        raise ValueError(f"{where}: {text!r} is not of the form 'member/variable'")
    return member, variable


class FISTree:
    """A tree of fuzzy inference systems, MATLAB's ``fistree``.

    Parameters
    ----------
    members : sequence of FIS or Type2FIS
        The systems, each with at least one input and one output, named uniquely by their ``name`` (which may not
        hold ``/``). A type-2 member is evaluated; :func:`fpid_core.fit` and the C export refuse it.
    connections : iterable of (str, str)
        ``("from_member/output", "to_member/input")``: the output's value is the input's. An input takes at most
        one connection; an output may feed several inputs. The connections may not form a cycle.
    outputs : sequence of str, optional
        The tree's outputs as ``"member/output"``, in order. Default: every member output no connection reads, in
        member order (MATLAB's default).
    name : str, optional

    Raises
    ------
    ValueError
        Naming the member, the variable and the value at fault: an unknown member or variable, a connection from
        an input or to an output, an input fed twice, a cycle, a duplicate member name or output.

    Notes
    -----
    MATLAB's input-to-input connections (two member inputs reading one value) are not supported. A tree is
    immutable; :meth:`with_members` gives one of the same wiring with other members (a fit does).
    """

    def __init__(self, members: Sequence[FIS | Type2FIS], connections: Iterable[tuple[str, str]] = (),
                 outputs: Sequence[str] | None = None, name: str = "fistree") -> None:
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {name!r}")
        self._name = name
        ms = tuple(members)
        if not ms:
            raise ValueError("members: a FIS tree needs at least one member")
        index: dict[str, int] = {}
        for k, m in enumerate(ms):
            if not isinstance(m, (FIS, Type2FIS)):
                raise TypeError(f"members[{k}] must be a fpid_core.FIS or Type2FIS, got {type(m).__name__}")
            if not m.name or "/" in m.name:
                raise ValueError(f"members[{k}]: the name {m.name!r} must be non-empty and hold no '/' "
                                 "(ports are written member/variable)")
            if m.name in index:
                raise ValueError(f"members[{index[m.name]}] and members[{k}] are both named {m.name!r}")
            if m.n_inputs == 0 or m.n_outputs == 0:
                raise ValueError(f"member {m.name!r}: a member needs at least one input and one output (it has "
                                 f"{m.n_inputs} and {m.n_outputs})")
            index[m.name] = k
        self._members = ms
        self._index = index
        conns: list[tuple[str, str]] = []
        wires: list[tuple[int, int, int, int]] = []
        for k, c in enumerate(connections):
            where = f"connection {k + 1}"
            if isinstance(c, str) or not isinstance(c, Sequence) or len(c) != 2:
                raise ValueError(f"{where}: {c!r} must be a pair ('member/output', 'member/input')")
            fm, fv = self._port(c[0], "output", f"{where} (from)")
            tm, tv = self._port(c[1], "input", f"{where} (to)")
            conns.append((str(c[0]), str(c[1])))
            wires.append((fm, fv, tm, tv))
        self._connections = tuple(conns)
        self._wires = wires
        self._outputs_given = outputs is not None
        out_ports: list[tuple[int, int]] = []
        if outputs is not None:
            if isinstance(outputs, str):
                raise ValueError(f"outputs must be a sequence of 'member/output' names, got the string {outputs!r}")
            out_ports = [self._port(o, "output", f"outputs[{k}]") for k, o in enumerate(outputs)]
        self._out_ports = out_ports
        self._engines: dict[tuple[int, str], _core.FisTree] = {}
        # The wiring is checked once here (a cycle, an input fed twice), by the core, with the members' own
        # engines; their compile errors name the member's part at fault.
        tree = self._build(101, "linspace")
        self._engines[(101, "linspace")] = tree
        self._input_ports = tuple(tuple(p) for p in tree.input_ports)
        self._output_ports = tuple(tuple(p) for p in tree.output_ports)
        self._order = tuple(tree.order)

    def _port(self, text: Any, kind: str, where: str) -> tuple[int, int]:
        member, variable = split_port(text, where)
        if member not in self._index:
            raise ValueError(f"{where}: no member named {member!r} (members: {', '.join(self._index)})")
        m = self._members[self._index[member]]
        own = m.outputs if kind == "output" else m.inputs
        other = m.inputs if kind == "output" else m.outputs
        names = [v.name for v in own]
        if variable not in names:
            if variable in (v.name for v in other):
                side = "from an output" if kind == "output" else "to an input"
                other_kind = "input" if kind == "output" else "output"
                raise ValueError(f"{where}: {text!r} is an {other_kind} of {member!r}; a connection goes {side}"
                                 + (" (MATLAB's input-to-input connections are not supported)"
                                    if kind == "output" else ""))
            raise ValueError(f"{where}: member {member!r} has no {kind} {variable!r} (its {kind}s: "
                             f"{', '.join(names)})")
        if names.count(variable) > 1:
            raise ValueError(f"{where}: member {member!r} has {names.count(variable)} {kind}s named {variable!r}")
        return self._index[member], names.index(variable)

    def _build(self, samples: int, sampling: str) -> _core.FisTree:
        engines = [(m.name, engine_of(m, samples, sampling)) for m in self._members]
        return _core.FisTree(engines, self._wires, self._out_ports)

    def _engine(self, samples: int = 101, sampling: str = "linspace") -> _core.FisTree:
        """The compiled tree for this output sampling (cached), of the members' cached engines."""
        key = sampling_key(samples, sampling)
        tree = self._engines.get(key)
        if tree is None:
            tree = self._build(*key)
            self._engines[key] = tree
        return tree

    # -- structure -------------------------------------------------------------------------------------
    name = property(lambda self: self._name)
    @property
    def members(self) -> tuple[FIS | Type2FIS, ...]:
        """The member systems (a tuple), in the order given."""
        return self._members
    connections = property(lambda self: self._connections, doc="The connections, ('from', 'to') pairs.")

    def member(self, name: str) -> FIS | Type2FIS:
        """The member named ``name`` (KeyError naming the members if none is)."""
        if name not in self._index:
            raise KeyError(f"no member named {name!r} (members: {', '.join(self._index)})")
        return self._members[self._index[name]]

    def _names(self, ports: Sequence[tuple[int, ...]], kind: str) -> tuple[str, ...]:
        out = []
        for m, v in ports:
            mem = self._members[m]
            out.append(f"{mem.name}/{(mem.outputs if kind == 'output' else mem.inputs)[v].name}")
        return tuple(out)

    @property
    def inputs(self) -> tuple[str, ...]:
        """The tree's inputs, ``"member/input"``: the columns of :meth:`evaluate`'s ``X``."""
        return self._names(self._input_ports, "input")

    @property
    def outputs(self) -> tuple[str, ...]:
        """The tree's outputs, ``"member/output"``: the columns of :meth:`evaluate`'s result."""
        return self._names(self._output_ports, "output")

    @property
    def outputs_listed(self) -> bool:
        """Whether the outputs were listed (else they are the unconnected member outputs)."""
        return self._outputs_given

    @property
    def order(self) -> tuple[str, ...]:
        """The member names in evaluation order: each after every member that feeds it, ties in member order."""
        return tuple(self._members[m].name for m in self._order)

    @property
    def input_ports(self) -> tuple[tuple[int, int], ...]:
        """``(member index, input index)`` of each tree input."""
        return self._input_ports  # type: ignore[return-value]

    @property
    def output_ports(self) -> tuple[tuple[int, int], ...]:
        """``(member index, output index)`` of each tree output."""
        return self._output_ports  # type: ignore[return-value]

    @property
    def wires(self) -> tuple[tuple[int, int, int, int], ...]:
        """Each connection as ``(from member, its output, to member, its input)`` indices."""
        return tuple(self._wires)

    @property
    def n_inputs(self) -> int:
        return len(self._input_ports)

    @property
    def n_outputs(self) -> int:
        return len(self._output_ports)

    def with_members(self, members: Sequence[FIS | Type2FIS]) -> FISTree:
        """A tree of the same wiring, name and outputs with ``members`` in place of the current ones (the same
        names and variables; ValueError otherwise, as the constructor)."""
        return FISTree(members, self._connections, self.outputs if self._outputs_given else None, self._name)

    # -- evaluation ------------------------------------------------------------------------------------
    def evaluate(self, X: Any, samples: int = 101, sampling: str = "linspace", threads: int | None = None) -> Any:
        """The tree's outputs for one input vector or a batch, in one core call.

        Parameters
        ----------
        X : array_like
            Shape ``(n_inputs,)`` or ``(n, n_inputs)``, the columns in the order of :attr:`inputs`.
        samples, sampling, threads
            As :meth:`FIS.evaluate`, for every member.

        Returns
        -------
        float, or ndarray
            As :meth:`FIS.evaluate`: one row gives a float (one output) or shape ``(n_outputs,)``; a batch
            ``(n,)`` or ``(n, n_outputs)``, the columns in the order of :attr:`outputs`.
        """
        return evaluate_rows(self._engine(samples, sampling), X, threads)

    __call__ = evaluate

    # -- display and comparison ------------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        return (isinstance(other, FISTree) and self._name == other._name and self._members == other._members
                and self._connections == other._connections and self.outputs == other.outputs
                and self._outputs_given == other._outputs_given)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        conns = "".join(f"\n    {a} -> {b}" for a, b in self._connections)
        return (f"<FISTree '{self._name}': members {', '.join(self.order)} (evaluation order)\n"
                f"  inputs: {', '.join(self.inputs)}\n  outputs: {', '.join(self.outputs)}\n"
                f"  connections:{conns or ' none'}>")


def renamed(fis: FIS | Type2FIS, name: str) -> FIS | Type2FIS:
    """``fis`` under another name, all else the same (a tree names its members by their systems' names)."""
    if isinstance(fis, Type2FIS):
        upper = renamed(fis.upper, name)
        assert isinstance(upper, FIS)
        return Type2FIS(upper, fis.input_lower, fis.output_lower or None, type_reduction=fis.type_reduction)
    return FIS(name, fis.type, and_method=fis.and_method, or_method=fis.or_method, imp_method=fis.imp_method,
               agg_method=fis.agg_method, defuzz=fis._defuzz, inputs=fis.inputs, outputs=fis.outputs,
               rules=fis.rules, clamp_inputs=fis.clamp_inputs, no_fire_value=fis.no_fire_value)
