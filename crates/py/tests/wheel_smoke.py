"""Smoke test of an installed wheel (`make test-wheel`): run with the python of a fresh venv that
holds only numpy and the wheel, outside the repository, with README.md's path as argument.

It checks that `dastar_rs` comes from site-packages as an abi3 extension, runs every ```python
block of the README (as crates/py/tests/test_readme.py does in the dev venv), and that the
optional modules say which extra they need instead of failing obscurely."""

import importlib
import re
import sys
import sysconfig
from pathlib import Path


def main(readme: Path) -> None:
    import dastar_rs
    from dastar_rs import _dastar_rs

    site = Path(sysconfig.get_paths()["purelib"]).resolve()
    native = Path(_dastar_rs.__file__).resolve()
    assert native.is_relative_to(site), f"dastar_rs imported from {native}, not the venv's {site}"
    assert ".abi3." in native.name, f"not an abi3 extension: {native.name}"
    assert (native.parent / "py.typed").is_file() and (native.parent / "_dastar_rs.pyi").is_file()
    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(encoding="utf-8"), flags=re.DOTALL)
    assert blocks, f"no Python example in {readme}"
    for block in blocks:
        exec(compile(block, str(readme), "exec"), {})
    for module, extra in (("dastar_rs.sweep", "ray"), ("dastar_rs.plot", "plot")):
        try:
            importlib.import_module(module)
        except ImportError as err:
            assert f"dastar-rs[{extra}]" in str(err), err
        else:
            raise AssertionError(f"{module} imported without its extra in a numpy-only venv")
    print(f"wheel ok: dastar_rs {dastar_rs.__version__} from {native.name}; {len(blocks)} README examples ran")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
