"""The exception hierarchy lives in hymac.errors: the command line maps a class to an exit
status (bad input 2, divergence 3), so every room raises the same classes."""

from hymac import errors


def test_divergences_are_one_family_defined_once():
    from hymac.control import sampled_loop
    from hymac.simulation import api

    assert issubclass(errors.LoopDivergence, errors.DivergenceError)
    assert issubclass(errors.DivergenceError, errors.HymacError)
    assert not issubclass(errors.DivergenceError, errors.InputError)
    # the old import paths are the same classes, not copies
    assert api.DivergenceError is errors.DivergenceError
    assert sampled_loop.LoopDivergence is errors.LoopDivergence


def test_a_long_value_is_cut_with_its_length_and_the_object_keeps_it():
    # audit 13: an unknown key holding a 3 MB string gave a 3 MB one-line error
    big = "B" * 3_000_000
    e = errors.InputError("motions.lift.zzz", big, "unknown key")
    assert len(str(e)) < 2 * errors.MAX_SHOWN + 100
    assert "'... (3,000,000 characters): unknown key" in str(e)
    assert e.value is big
    short = errors.InputError("five_bar.ground", "-200 mm", "must be > 0 m")
    assert str(short) == "five_bar.ground = '-200 mm': must be > 0 m"
    assert str(errors.InputError("x", 10 ** 44, "c")) == f"x = {10 ** 44}: c"
    key = "motions.lift." + "k" * 3_000                     # an unknown key's own name
    assert str(errors.InputError(key, 1, "unknown key")).endswith(
        "... (3,013 characters) = 1: unknown key")


def test_a_deeply_nested_value_is_shown_in_brief_without_recursion():
    # audit 13: 20,000 nested tables gave "RecursionError ... while getting the repr"
    deep = {}
    inner = deep
    for _ in range(20_000):
        inner["a"] = {}
        inner = inner["a"]
    text = str(errors.InputError("a.a", deep, "unknown key"))
    assert text.startswith("a.a = {'a': {'a': {") and "..." in text and len(text) < 300
    assert "(5,000 items)" in str(errors.InputError("x", list(range(5000)), "c"))
    assert str(errors.InputError("x", [1, {"b": 2, "a": 1}], "c")) == "x = [1, {'b': 2, 'a': 1}]: c"


def test_one_container_walk_measures_error_values_and_parsed_input():
    # the walk of errors._small and of io.parse_toml's nesting limit (formerly two twins)
    from hymac import io

    value = [1, [2, {"a": [], ("k",): 3}]]          # 4 levels; 2 + 2 + 4 + 0 + 1 items
    assert errors.container_extent(value, 10) == (4, 9)
    assert errors.container_extent(7, 10) == (0, 0)
    assert errors.container_extent([], 0) == (1, 0)      # over a limit of 0 levels
    deep = inner = []
    for _ in range(50_000):                             # far beyond the recursion limit
        inner.append([])
        inner = inner[0]
    depth, _ = errors.container_extent(deep, io.MAX_NESTING)
    assert depth == io.MAX_NESTING + 1                  # stopped at the first level beyond
    assert errors.container_extent(list(range(5000)), 8, 1000)[1] > 1000
    # the error's "in brief" threshold: 8 levels shown in full, 9 in brief
    eight = nine = 0
    for _ in range(8):
        eight = [eight]
    nine = [eight]
    assert str(errors.InputError("x", eight, "c")) == f"x = {eight!r}: c"
    assert str(errors.InputError("x", nine, "c")) != f"x = {nine!r}: c"


def test_a_value_not_given_reads_as_such():
    # audit 14, item 4: "--servo-motor = None" read as if the user had typed None
    assert str(errors.InputError("--servo-motor", None, "is needed")) == \
        "--servo-motor = not given: is needed"
    assert str(errors.InputError("x", "None", "y")) == "x = 'None': y"     # typed: quoted
