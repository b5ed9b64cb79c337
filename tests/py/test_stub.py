"""The type stub of the native module (python/junctura/_native.pyi) ships in the wheel and
agrees with the module: every public name, every parameter and every default; the
package `junctura` re-exports the native names, the same objects. `make stubtest` checks
the stub with mypy.stubtest besides."""

import ast
import inspect
from importlib import resources
from pathlib import Path

import junctura
import junctura._native as native

STUB = Path(__file__).resolve().parents[2] / "python" / "junctura" / "_native.pyi"


def stub_functions():
    tree = ast.parse(STUB.read_text())
    return {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}, {
        n.name for n in tree.body if isinstance(n, ast.ClassDef)
    }


def test_stub_is_in_the_installed_package():
    files = resources.files("junctura")
    assert (files / "_native.pyi").is_file()
    assert (files / "py.typed").is_file()


def test_every_public_name_is_in_the_stub_and_back():
    functions, classes = stub_functions()
    public = {n for n in dir(native) if not n.startswith("_")}
    assert public == {n for n in set(functions) | classes if not n.startswith("_")}
    for name in functions:
        assert callable(getattr(native, name)), name


def test_the_package_reexports_the_native_names():
    _, classes = stub_functions()
    batch_bindings = {"batch_plan", "batch_item", "batch_summary"}
    native_public = {n for n in dir(native) if not n.startswith("_")} - batch_bindings
    assert set(junctura.__all__) == native_public | {"__version__", "batch", "BatchRecord"}
    for name in native_public | {"__version__", "_force_panic"}:
        assert getattr(junctura, name) is getattr(native, name), name
    assert junctura.JuncturaError.__module__ == "junctura"
    assert issubclass(junctura.JuncturaError, ValueError)
    for name in classes - {"JuncturaError"}:
        assert getattr(junctura, name).__module__ == "junctura", name


def test_stub_signatures_match_the_module():
    functions, _ = stub_functions()
    for name, node in functions.items():
        sig = inspect.signature(getattr(native, name))
        args = node.args
        stub_params = [a.arg for a in args.posonlyargs + args.args] + [a.arg for a in args.kwonlyargs]
        assert stub_params == list(sig.parameters), name
        kw_defaults = {a.arg: d for a, d in zip(args.kwonlyargs, args.kw_defaults)}
        for p in sig.parameters.values():
            if p.kind is inspect.Parameter.KEYWORD_ONLY:
                assert kw_defaults[p.name] is not None, f"{name}({p.name}) has no default in the stub"
                assert ast.literal_eval(kw_defaults[p.name]) == p.default, f"{name}({p.name})"


def test_batch_takes_the_analysis_defaults_of_analyze():
    batch = inspect.signature(junctura.batch).parameters
    analyze = inspect.signature(junctura.analyze).parameters
    for name in ["ray_count", "cone_angle", "aggregate", "k_neighbors", "ray_seed"]:
        assert batch[name].default == analyze[name].default, name
        assert batch[name].kind is inspect.Parameter.KEYWORD_ONLY
