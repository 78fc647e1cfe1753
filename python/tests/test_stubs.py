"""Every public name of the package has its stub in ``__init__.pyi``: the module's
names, and each public class's methods and properties."""
import ast
import inspect
import pathlib

import antik

STUBS = pathlib.Path(antik.__file__).with_name("__init__.pyi")


def stubbed():
    tree = ast.parse(STUBS.read_text())
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(t.id for t in targets if isinstance(t, ast.Name))
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name if isinstance(n, ast.FunctionDef) else n.target.id
                for n in node.body
                if isinstance(n, ast.FunctionDef) or (isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name))
            }
    return names, members


def test_every_public_name_has_a_stub():
    names, members = stubbed()
    missing = sorted(set(antik.__all__) - names)
    assert not missing, f"no stub for {missing}"
    for cls_name in antik.__all__:
        cls = getattr(antik, cls_name)
        if not inspect.isclass(cls):
            continue
        public = {n for n, _ in inspect.getmembers(cls) if not n.startswith("_")}
        missing = sorted(public - members.get(cls_name, set()))
        assert not missing, f"antik.{cls_name}: no stub for {missing}"
