"""The package surface: every public name documented, stubs shipped, names as the issue fixes them."""

import inspect
import pathlib

import omnisynth

REQUIRED = ["solve", "solve_batch", "Trajectory", "Table", "TableError", "build_table", "Robot"]


def test_required_names_and_docstrings():
    for name in REQUIRED:
        assert hasattr(omnisynth, name), name
    assert omnisynth.__doc__ and "omnisynth" in omnisynth.__doc__
    assert issubclass(omnisynth.TableError, OSError)
    for name in omnisynth.__all__:
        obj = getattr(omnisynth, name)
        if isinstance(obj, (str, bool)):
            continue
        assert (obj.__doc__ or "").strip(), f"{name} has no docstring"
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                assert (getattr(member, "__doc__", None) or "").strip(), f"{name}.{attr} has no docstring"
    for attr in ["time", "family", "structure", "segments", "end_pose", "sample", "sample_many"]:
        assert hasattr(omnisynth.Trajectory, attr), attr
    for attr in ["embedded", "load", "cost", "lower_bound", "solve", "family_at", "extent", "spec"]:
        assert hasattr(omnisynth.Table, attr), attr
    sig = omnisynth.build_table.__text_signature__
    assert "backend='auto'" in sig and "progress=True" in sig


def test_stubs_and_marker_are_installed():
    pkg = pathlib.Path(omnisynth.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = (pkg / "_omnisynth.pyi").read_text()
    for name in REQUIRED + ["GridSpec", "first_order_time", "gpu_adapter"]:
        assert f"{name}" in stub, name


def test_first_order_time_is_a_lower_limit():
    # T(s q) / s tends to the first-order time as s -> 0.
    q = (1.0, 0.5, 0.3)
    f = omnisynth.first_order_time(q)
    s = 1e-4
    assert abs(omnisynth.solve((s * q[0], s * q[1], s * q[2])).time / s - f) < 1e-2 * f
