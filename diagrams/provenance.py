"""Where a run's numbers came from: the CPU, the package versions and the code's revision.

The simulation is deterministic for a given scenario and seed on one machine, but not
across CPUs: numpy's vectorised transcendental functions (and so the meshes, the pile, the
noise) differ in the last bit between, e.g., an Intel Xeon with AVX-512 and an AMD EPYC
with AVX2, and a settling pile or a grasp amplifies a last-bit difference into another
outcome.  Session 7 found it: the same commit and seed gave other picks on its AMD EPYC
than session 6's Intel Xeon.  ``summary.json`` and ``campaign.json`` record this, and a
resumed campaign says when it goes on on another machine."""

from __future__ import annotations

import platform
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PACKAGES = ("drake", "numpy", "opencv-python-headless", "scipy", "ruckig")
SIMD_FLAGS = ("avx512f", "avx2", "fma")  # the ones numpy's dispatch picks between
ROOT = Path(__file__).resolve().parents[1]  # the source tree this process imported
CODE_PATHS = ("systems", "diagrams", "models", "benchmarks", "pyproject.toml")


def code_revision(root: Path = ROOT) -> dict | None:
    """{"commit": the git HEAD of ``root``, "modified": whether its code files (CODE_PATHS,
    tracked ones) differ from it}; None where ``root`` is not a git checkout (an installed
    copy) or git is missing."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              timeout=20, check=True).stdout

    try:
        commit = git("rev-parse", "HEAD").strip()
        status = git("status", "--porcelain", "--untracked-files=no", "--", *CODE_PATHS)
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit, "modified": bool(status.strip())}


def _cpuinfo() -> tuple[str, tuple[str, ...]]:
    """(model name, the SIMD_FLAGS it has) from /proc/cpuinfo; the platform's own name and
    no flags where there is none (not Linux)."""
    info = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                info.setdefault(key.strip(), value.strip())
                if "model name" in info and "flags" in info:
                    break
    except OSError:
        pass
    have = set(info.get("flags", "").split())
    model = info.get("model name") or platform.processor() or platform.machine()
    return model, tuple(x for x in SIMD_FLAGS if x in have)


@lru_cache(maxsize=1)
def environment() -> dict:
    """{"cpu", "simd", "python", "packages": {name: version}, "code": code_revision()} of
    this process."""
    model, flags = _cpuinfo()
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"cpu": model, "simd": list(flags), "python": platform.python_version(),
            "packages": versions, "code": code_revision()}


def differences(old: dict | None, new: dict) -> list[str]:
    """What differs between two ``environment()`` records (``old`` None: nothing known)."""
    if not old:
        return []
    out = [f"{k}: {old.get(k)} -> {new.get(k)}" for k in ("cpu", "simd", "python")
           if old.get(k) != new.get(k)]
    if "code" in old and old.get("code") != new.get("code"):  # (older records have none)
        out.append(f"code: {_describe(old['code'])} -> {_describe(new.get('code'))}")
    po, pn = old.get("packages") or {}, new.get("packages") or {}
    out += [f"{k}: {po.get(k)} -> {pn.get(k)}" for k in sorted(set(po) | set(pn))
            if po.get(k) != pn.get(k)]
    return out


def _describe(code: dict | None) -> str:
    if not code:
        return "unknown"
    return code["commit"][:10] + (" (modified)" if code.get("modified") else "")
