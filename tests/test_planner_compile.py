"""The compiled-solver cache: one compile per library, however many processes start together."""

from __future__ import annotations

import platform
import threading
import time

import casadi as ca

import juggling_studio.planner.compile as compile_mod


def test_concurrent_starts_compile_once(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("JUGGLING_STUDIO_CACHE", str(tmp_path))
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 1)
    nlp = {"x": x, "p": p, "f": ca.dot(x, x) + p, "g": x[0] + x[1]}
    calls = []

    def slow_compile(name, plugin, nlp, opts, so_file, verbose):
        calls.append(name)
        time.sleep(0.3)            # long enough for the other starts to find no library yet
        so_file.write_bytes(b"lib")

    monkeypatch.setattr(compile_mod, "_compile", slow_compile)
    paths = []
    threads = [threading.Thread(target=lambda: paths.append(compile_mod.compiled_library("t", "ipopt", nlp, {})))
               for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1
    assert len(set(paths)) == 1 and paths[0].read_bytes() == b"lib"
    assert not list(tmp_path.glob("planner/*.lock"))


def test_a_library_is_keyed_by_the_cpu_it_was_compiled_for(tmp_path, monkeypatch) -> None:
    """-march=native code from another machine (a shared or copied cache) is never loaded here."""
    monkeypatch.setenv("JUGGLING_STUDIO_CACHE", str(tmp_path))
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 1)
    nlp = {"x": x, "p": p, "f": ca.dot(x, x) + p, "g": x[0] + x[1]}
    here = compile_mod.library_path("t", "ipopt", nlp)
    assert compile_mod.cpu_key().startswith(platform.machine() + " ") and len(compile_mod.cpu_key().split()) > 5
    monkeypatch.setattr(compile_mod, "cpu_key", lambda: "x86_64 sse2")   # an older CPU
    elsewhere = compile_mod.library_path("t", "ipopt", nlp)
    assert elsewhere != here and elsewhere.parent == here.parent
