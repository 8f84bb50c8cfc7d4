"""Experiment drivers behind the CLI (what writes results/)."""

from __future__ import annotations

import ast
import hashlib
import subprocess


def git_commit() -> str:
    """The git commit of the working tree (with ``+dirty`` when it has changes), or unknown."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


#: The code an episode's crane and shield run (the simulator, the envs and tasks, the
#: reduced model, the stability model, the shield, the parameters): what
#: :func:`code_version` compares.
SHIELD_CODE = (
    "crane_gym/params.py",
    "crane_gym/sim",
    "crane_gym/envs",
    "crane_gym/tasks",
    "crane_gym/dynamics",
    "crane_gym/stability",
    "crane_gym/wrappers",
)


def _is_string_statement(node: ast.AST) -> bool:
    """A bare string literal as a statement: a docstring or an attribute doc (no effect)."""
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)


class _NoDocstrings(ast.NodeTransformer):
    """Drops string statements (docstrings, attribute docs); comments never reach the AST."""

    def generic_visit(self, node: ast.AST) -> ast.AST:
        super().generic_visit(node)
        for field in ("body", "orelse", "finalbody"):
            body = getattr(node, field, None)
            if isinstance(body, list) and body and all(isinstance(b, ast.stmt) for b in body):
                kept = [b for b in body if not _is_string_statement(b)]
                setattr(node, field, kept or ([ast.Pass()] if field == "body" else []))
        return node


def source_digest(path: str, data: bytes) -> str:
    """A file's digest as code: a Python file's syntax tree without docstrings and comments
    (a change to either leaves it the same), any other file's bytes."""
    if path.endswith(".py"):
        try:
            tree = _NoDocstrings().visit(ast.parse(data))
            data = ast.dump(tree, include_attributes=False).encode()
        except (SyntaxError, ValueError):
            pass
    return hashlib.sha1(data).hexdigest()


def code_version(commit: str, paths: tuple[str, ...] = SHIELD_CODE) -> str | None:
    """A digest of ``paths`` at ``commit`` (a result's recorded commit) as code
    (:func:`source_digest`): two commits with the same version ran the same crane and
    shield, whatever else changed, comments and docstrings included. None where that is not
    known (a ``+dirty`` or ``unknown`` commit, a commit this clone lacks, no git)."""
    if not commit or commit == "unknown" or commit.endswith("+dirty"):
        return None
    try:
        listing = subprocess.run(
            ["git", "ls-tree", "-r", commit, "--", *paths], capture_output=True, text=True, check=True
        ).stdout.split("\n")
        blobs = [line.split(None, 3)[2:] for line in listing if line.strip()]
        if not blobs:
            return None
        batch = subprocess.run(
            ["git", "cat-file", "--batch"],
            input="".join(f"{sha}\n" for sha, _ in blobs).encode(),
            capture_output=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    digest, at = hashlib.sha1(), 0
    for _, path in blobs:
        end = batch.index(b"\n", at)
        size = int(batch[at:end].split()[2])
        digest.update(f"{path}\0{source_digest(path, batch[end + 1 : end + 1 + size])}\n".encode())
        at = end + 1 + size + 1
    return digest.hexdigest()[:12]
