"""Every engine implements runtime.engine.Engine, every format names a registered engine, and
every locator takes the one shape locate(scope, block, record, inner); the text engine's
numpy brace finder agrees with its regular expressions."""

import importlib
import inspect

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modelgram.runtime import registry
from modelgram.runtime.engine import Engine, Locate


def _methods(protocol) -> dict[str, inspect.Signature]:
    """The protocol's methods and their signatures without `self`."""
    out = {}
    for name, member in vars(protocol).items():
        if callable(member) and not name.startswith("_"):
            sig = inspect.signature(member)
            out[name] = sig.replace(parameters=list(sig.parameters.values())[1:])
    return out


def _takes(fn, sig: inspect.Signature) -> bool:
    """fn can be called with the protocol's positional arguments, and with no more required."""
    params = inspect.signature(fn).parameters.values()
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    required = [p for p in positional if p.default is p.empty]
    wanted = len(sig.parameters)
    keyword_only = [p for p in params if p.kind == p.KEYWORD_ONLY and p.default is p.empty]
    return len(required) <= wanted <= len(positional) and not keyword_only


@pytest.mark.parametrize("name", sorted(registry.ENGINES))
def test_every_engine_implements_the_protocol(name):
    module = importlib.import_module(registry.ENGINES[name])
    methods = _methods(Engine)
    assert set(methods) == {"parse", "build", "coerce", "content", "complete", "locator"}
    for method, sig in methods.items():
        fn = getattr(module, method, None)
        assert callable(fn), f"{name} has no {method}"
        assert _takes(fn, sig), f"{name}.{method}{inspect.signature(fn)} does not take {sig}"


def test_every_format_names_a_registered_engine():
    for spec in registry.formats():
        assert spec.engine in registry.ENGINES, spec.id
        assert spec.engine_module() is importlib.import_module(registry.ENGINES[spec.engine])


def test_lines_is_an_engine_of_its_own():
    assert registry.get("obj").engine == registry.get("mtl").engine == "lines"
    text = importlib.import_module(registry.ENGINES["text"])
    assert not any(name.startswith("_is_") for name in vars(text))


@pytest.mark.parametrize("fmt, pattern", [("md2", "*.md2"), ("md5", "*.md5mesh"),
                                          ("obj", "*.obj"), ("ogre", "*.mesh.xml")])
def test_every_locator_takes_the_one_shape(fmt, pattern):
    from conftest import corpus_files
    files = corpus_files(fmt, pattern)
    if not files:
        pytest.skip(f"no {fmt} corpus")
    spec = registry.detect(files[0].read_bytes()[:registry.HEAD], files[0].name)
    engine = spec.engine_module()
    locate = engine.locator(spec.grammar, engine.complete(spec.grammar, spec.parse(
        files[0].read_bytes())))
    shape = inspect.signature(Locate.__call__)
    inspect.signature(locate).bind(*[None] * (len(shape.parameters) - 1))
    inspect.signature(locate).bind("", None, "field")          # inner is optional
    assert callable(locate.dtype)


def test_the_lines_locator_finds_each_part_a_path_names():
    spec = registry.get("obj")
    doc = spec.parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n  f 1 2 3\nf 1  3 4\nusemtl  red\n")
    locate = spec.engine_module().locator(spec.grammar, doc)
    assert locate("", "statements", 1, 0) == (5, 1)
    assert locate("/statements/1", "sizes", 1, 0) == (6, 1)
    assert locate("/statements/1", "sizes", 1, 2) == (6, 6)
    assert locate("/statements/1", "index", 4) == (6, 6)        # flat corner 4: row 1's second
    assert locate("/statements/1", "index", 0) == (5, 5)
    assert locate("/statements/2", None, "args", 1) == (7, 10)
    assert locate("", "statements", 9, 0) is None


def test_the_lines_engine_reads_any_corner_syntax():
    """Nothing of OBJ's corners is in the engine: another separator and other slot sets read,
    write and locate the same way, in bulk and line by line."""
    from modelgram.runtime.document import Document
    from modelgram.runtime import lines
    syntax = lines.CornerSyntax(":", {"p": (0,), "p:q": (0, 1), "p::r": (0, 2)})
    grammar = lines.LineGrammar(name="toy", corners=syntax, statements=(
        lines.Numbers("p", arity=(2,)), lines.Numbers("q", arity=(1,)),
        lines.Numbers("r", arity=(1,)),
        lines.References("e", streams=("p", "q", "r"), min_corners=2)))
    rows = "".join(f"e {i}:1 {i + 1}:1\n" for i in range(1, 40))
    text = ("p 1 2\np 3 4\nq 5\nr 6\n" + rows + "e 1::1  2::1\ne 1 2:1\ne 1/2\n").encode()
    doc = lines.parse(grammar, text, "toy")
    items = doc.data["statements"]
    bulk = next(it for it in items if it.get("form") == "p:q")
    assert len(bulk["sizes"]) == 39 and bulk["index"][0].tolist() == [1, 1, 0]
    assert [it.get("form") for it in items[-3:]] == ["p::r", "mixed", "p"]
    assert items[-2]["forms"] == ("p", "p:q")
    assert [f.code for f in doc.meta["findings"]] == ["TEXT_CORNER"]
    assert lines.build(grammar, doc) == text
    canonical = lines.build(grammar, Document("toy", {"statements": items[:-1]}))
    assert canonical.endswith(b"e 1::1 2::1\ne 1 2:1\n")
    with pytest.raises(ValueError):
        # "1:2::4" and "1::3:4": as many separators and empty slots
        lines.CornerSyntax(":", {"p": (0,), "p:q::s": (0, 1, 3), "p::r:s": (0, 2, 3)})


_BRACE_TEXTS = st.text(alphabet="{} \t\n\xa0\x85\x1fa1.-e\u20ac", max_size=60)


@settings(deadline=None, max_examples=300, derandomize=True)
@given(_BRACE_TEXTS)
def test_innermost_braces_found_by_numpy_are_the_regex_ones(text):
    """The text engine finds innermost brace pairs and whether they hold only number
    characters over the text's codes: the same spans (blanks stripped as str.strip does) and
    verdicts as the regular expressions, which stay the way past latin-1."""
    from modelgram.runtime import text as engine
    spans = list(engine._Braces(text))
    expected = []
    for m in engine._BRACED.finditer(text):
        a, z = m.span(1)
        inner = text[a:z]
        a, z = a + len(inner) - len(inner.lstrip()), z - len(inner) + len(inner.rstrip())
        expected.append((a, z) if z > a else (m.start(1), m.start(1)))
    assert spans == expected
    clean = engine._Braces(text).clean(spans, engine._NUMBER_TABLE)
    if clean is not None:
        assert clean == [z > a and bool(engine._NUMBER_CHARS.fullmatch(text, a, z)) or z == a
                         for a, z in spans]


@settings(deadline=None, max_examples=200, derandomize=True)
@given(st.lists(st.floats(width=32, allow_nan=False, allow_infinity=True), min_size=1,
                max_size=50))
def test_float32_values_are_spelled_with_their_own_digits(values):
    """shortest_decimals: each float32 becomes the decimal of fewest places that reads back as
    the same float32 (what the writers then spell), never a value that reads back otherwise."""
    import numpy as np
    from modelgram.runtime.textual import MAX_DECIMALS, shortest_decimals
    x = np.array(values, np.float32)
    y = shortest_decimals(x)
    assert y.dtype == np.float64 and np.array_equal(y.astype(np.float32), x)
    assert np.array_equal(np.signbit(y), np.signbit(x))
    short = np.isfinite(x) & (np.abs(x) < 4e6) & (      # a decimal of few places has it
        np.round(x.astype(np.float64), MAX_DECIMALS).astype(np.float32) == x)
    assert np.array_equal(np.round(y[short], MAX_DECIMALS), y[short])
    assert shortest_decimals(np.array([1.3521349430084229], np.float32)).tolist() == [1.352135]
    assert shortest_decimals(np.array([0.1], np.float64)).tolist() == [0.1]     # float64 kept


_MANTISSAS = st.from_regex(r"\A[-+]?(?:[0-9]{1,9}(?:\.[0-9]{0,8})?|\.[0-9]{1,8})\Z", fullmatch=True)
_SPELLED = st.one_of(
    _MANTISSAS,
    st.tuples(_MANTISSAS, st.sampled_from("eE"), st.from_regex(r"\A[-+]?[0-9]{1,3}\Z",
                                                                fullmatch=True)).map("".join),
    st.sampled_from(["inf", "-inf", "nan", "1.000000000000000000001", "1e400", "-0.0", "-0e5",
                     "123456789012345678", "4.9e-324"]),
    st.floats(allow_nan=False).map(repr),
)


@settings(deadline=None, max_examples=300, derandomize=True)
@given(st.lists(_SPELLED, min_size=1, max_size=40), st.sampled_from([" ", "  \n\t"]))
def test_numbers_read_at_once_are_the_doubles_strtod_gives(tokens, blank):
    """read_numbers (decimals, exponents, inf, nan, long spellings: most at once) gives each
    token's very double, as float() reads it, sign of zero included; a malformed token makes
    it None."""
    import numpy as np
    from modelgram.runtime.textual import read_numbers, token_bounds
    text = (" " + blank.join(tokens)).encode()
    buf = np.frombuffer(text, np.uint8)
    starts, ends = token_bounds(buf)
    got = read_numbers(text, buf, starts, ends)
    try:
        want = np.array([float(t) for t in tokens])
    except ValueError:
        assert got is None
        return
    assert got is not None and got.tobytes() == want.tobytes(), (tokens, got, want)


def test_numbers_with_malformed_exponents_are_refused():
    import numpy as np
    from modelgram.runtime.textual import read_numbers, token_bounds
    for bad in ["1e", "1e+", "1e5.5", "1e5.", "1ee5", "e5", "1.5e-", "--1", "1.2.3", "1e-5-"]:
        text = f" 1 {bad} 2".encode()
        buf = np.frombuffer(text, np.uint8)
        assert read_numbers(text, buf, *token_bounds(buf)) is None, bad


def test_numbers_with_digit_groups_are_refused():
    """Python's float() and numpy read '1_0' as 10; strtod, the formats and their tools do not.
    With few odd tokens and with many (each path of read_numbers), and in read_separated."""
    import numpy as np
    from modelgram.runtime.textual import read_numbers, read_separated, token_bounds
    for text in [b" 1 1_0 2", b" 1e1_0 2", b" nan 1_0", b" " + b" ".join([b"1e1"] * 40 + [b"1_0"])]:
        buf = np.frombuffer(text, np.uint8)
        assert read_numbers(text, buf, *token_bounds(buf)) is None, text
    assert read_separated(b"1,1_0,2", True) is None
    assert read_separated(b"1,1_0e1," * 3000 + b"2", True) is None      # chunked, exponents


@settings(deadline=None, max_examples=200, derandomize=True)
@given(st.lists(st.integers(0, 60), max_size=30, unique=True),
       st.lists(st.integers(0, 60), max_size=30, unique=True))
def test_each_mark_is_owned_by_the_last_start_before_it(starts, marks):
    """textual.owners (one merge) is the binary search it replaces, and None where a mark
    precedes every start or two marks share one."""
    import numpy as np
    from modelgram.runtime.textual import owners
    starts, marks = np.array(sorted(starts), np.int64), np.array(sorted(marks), np.int64)
    want = np.searchsorted(starts, marks, side="right") - 1
    got = owners(starts, marks)
    if len(marks) and (want[0] < 0 or (np.diff(want) == 0).any()):
        assert got is None
    else:
        assert got is not None and got.tolist() == want.tolist()


def test_numbers_read_in_a_helper_thread_refuse_a_bad_last_token():
    """Off the main thread numpy 1.26's fromstring only warns on a bad token and gives the
    numbers before it: a bad last token ("1 2x") had the token count and read as 1, 2."""
    import threading
    import numpy as np
    from modelgram.runtime.textual import fromstring
    got = {}

    def read():
        for text in (b"1 2x", "1 2x", b"1 1_0", b"1 2 3"):
            got[text] = fromstring(text, np.float64)
    worker = threading.Thread(target=read)
    worker.start()
    worker.join()
    assert got[b"1 2x"] is None and got["1 2x"] is None and got[b"1 1_0"] is None
    assert got[b"1 2 3"].tolist() == [1, 2, 3]
