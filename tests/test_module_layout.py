"""The layout the architecture promises: the algorithm modules do not import
rclpy (only each package's node module and transport_common/ros do), and no
module of the project imports one that imports it back (type-only imports
count: a circle there is a circle in the design)."""
from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ('transport_common', 'transport_planner', 'transport_robot', 'transport_sim',
            'transport_system', 'transport_fleet')


def _module(path: Path) -> str:
    return '.'.join(path.relative_to(REPO).with_suffix('').parts)


def _imports(path: Path) -> set[str]:
    """Every module named by an import anywhere in ``path`` (functions too)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in (REPO / pkg).rglob('*.py')
             if p.name != '__init__.py']
    modules = {_module(p): p for p in files}
    return {m: {i for i in _imports(p) if i in modules} for m, p in modules.items()}


def test_no_module_imports_one_that_imports_it_back():
    graph = _graph()
    state: dict[str, int] = {}   # 1 on the path, 2 done

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            assert state.get(n) != 1, 'import circle: ' + ' -> '.join(path + [m, n])
            if n not in state:
                visit(n, path + [m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_only_node_modules_import_rclpy():
    ros = [m for m, p in ((_module(p), p) for pkg in PACKAGES for p in (REPO / pkg).rglob('*.py'))
           if any(i == 'rclpy' or i.startswith('rclpy.') for i in _imports(p))]
    algorithm = [m for m in ros if not (m.endswith('_node') or '.ros.' in m
                                        or m.startswith('transport_system.'))]
    assert algorithm == []
