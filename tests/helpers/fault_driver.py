"""The fault-injection driver of the command-line tests: the command line in a fresh
process that signals itself at an exact call of a function (no timing).

Run as ``python -c SIGNAL_DRIVER TARGET SIGNAME WHEN ARGV...``: TARGET is
``module:Class.method``; WHEN is ``before`` or ``after`` the call, ``@n`` for the n-th
(default the first); ARGV the command line (``sweep-api ...`` runs the stand-alone sweep
entry point).
"""

import textwrap

SIGNAL_DRIVER = textwrap.dedent("""
    import importlib, os, signal, sys
    target, signame, when, argv = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    module, _, attr = target.partition(":")
    owner = importlib.import_module(module)
    *path, name = attr.split(".")
    for part in path:
        owner = getattr(owner, part)
    original = getattr(owner, name)
    calls = []

    def hooked(*args, **kwargs):
        calls.append(1)
        nth = int(when.split("@")[1]) if "@" in when else 1
        if when.startswith("before") and len(calls) == nth:
            os.kill(os.getpid(), getattr(signal, signame))
        result = original(*args, **kwargs)
        if when.startswith("after") and len(calls) == nth:
            os.kill(os.getpid(), getattr(signal, signame))
        return result

    setattr(owner, name, hooked)
    if argv[0] == "sweep-api":
        from mecanum_mj.cli.sweep import main
        sys.exit(main(argv[1:]))
    from mecanum_mj.cli import main
    sys.exit(main(argv))
""")
