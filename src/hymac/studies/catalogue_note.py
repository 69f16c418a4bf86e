"""The note a sizing command prints about its drive catalogue: which kind of catalogue each
pick came from (a catalogue given as several files, ``--catalogue a.toml b.toml``, may mix
sourced entries with example ones, invented values, and generated ones), so that a sourced
pick is not called invented and an invented pick is never taken for a product."""

from __future__ import annotations

__all__ = ["picks", "catalogue_note", "catalogue_statement", "catalogue_kind", "KINDS"]

#: The kinds of catalogue a summary's ``catalogue_kind`` names: its entries all sourced,
#: all example (invented values), all generated, or of more than one of these ("mixed", a
#: catalogue given as several files).
KINDS = ("sourced", "example (invented values)", "generated", "mixed")

_LABELS = ("chosen", "closest (none passes)")


def _kind(entry) -> str:
    return ("generated" if entry.generated else
            "example (invented values)" if entry.example else "sourced")


def catalogue_kind(catalogue) -> str:
    """The kind of a catalogue (:data:`KINDS`) from its motor entries' own flags: one kind
    when all are of it, else ``"mixed"``; a catalogue without motors by its file flags.

    Parameters
    ----------
    catalogue : DriveCatalogue
        Its ``servos`` and ``inductions`` carry ``generated`` / ``example``.
    """
    kinds = {_kind(e) for e in (*catalogue.servos, *catalogue.inductions)}
    if len(kinds) == 1:
        return kinds.pop()
    if kinds:
        return "mixed"
    return _kind(catalogue)


def _mix(catalogue) -> str:
    """``sourced, example (invented values) ...`` entries of a mixed catalogue, in
    :data:`KINDS` order."""
    kinds = {_kind(e) for e in (*catalogue.servos, *catalogue.inductions)}
    return " and ".join(k for k in KINDS if k in kinds)


def picks(summary: dict) -> list[tuple[str, str]]:
    """``(role, motor name)`` of every motor picked in a ``summary.json`` mapping: each
    arrangement's ``servo`` and ``constant_speed_motor`` entry, chosen or closest, once each
    (the roles ``"servo"``, ``"constant-speed motor"``)."""
    out: list[tuple[str, str]] = []

    def walk(node):
        if isinstance(node, dict):
            for key, role in (("servo", "servo"), ("constant_speed_motor",
                                                   "constant-speed motor")):
                side = node.get(key)
                if isinstance(side, dict):
                    for label in _LABELS:
                        pick = side.get(label)
                        if isinstance(pick, dict) and isinstance(pick.get("motor"), str) \
                                and (role, pick["motor"]) not in out:
                            out.append((role, pick["motor"]))
            for v in node.values():
                walk(v)
    walk(summary)
    return out


def catalogue_statement(summary: dict, catalogue) -> str | None:
    """The one statement about the catalogue a sizing makes, in ``summary.json``
    (``catalogue_note``), on stdout and in the report alike: what kind the catalogue is
    (``summary["catalogue_kind"]``, :func:`catalogue_kind`) and the kind of catalogue each
    pick came from; None for a sourced catalogue.

    Parameters
    ----------
    summary : dict
        The command's ``summary.json`` content (``catalogue_kind`` and the picks).
    catalogue : DriveCatalogue
        The catalogue the picks were made from (its entries' ``generated`` / ``example``).
    """
    kind = summary.get("catalogue_kind")
    if kind == "sourced":
        return None
    what = f"mixed ({_mix(catalogue)} entries)" if kind == "mixed" else kind
    entries = {("servo", e.name): e for e in catalogue.servos}
    entries.update({("constant-speed motor", e.name): e for e in catalogue.inductions})
    named = [(role, name, _kind(entries[(role, name)])) for role, name in picks(summary)
             if (role, name) in entries]
    if not named:
        return (f"the catalogue is {what}; no motor was picked" if kind == "mixed" else
                f"the catalogue is {what}; its entries are not products")
    kinds = {k for _, _, k in named}
    each = "; ".join(f"{role} {name}: {k}" for role, name, k in named)
    if kinds == {"sourced"}:
        return f"the catalogue is {what}; every pick is a sourced entry ({each})"
    return (f"the catalogue is {what}; the picks come from these kinds ({each}): the "
            "example and generated entries are not products")


def catalogue_note(summary: dict, catalogue) -> str | None:
    """:func:`catalogue_statement` as the command prints it (``note: ...``); None for a
    sourced catalogue."""
    text = catalogue_statement(summary, catalogue)
    return None if text is None else "note: " + text
