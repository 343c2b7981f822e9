"""Bad inputs of stridyn.bench and ``stridyn bench``."""

from bad_input_cases import A_FOLDER, UNDER_A_FILE, Case, CliCase
from stridyn.bench import plan, speed_ratio, summarize
from stridyn.errors import InputError, UnknownOptionError

CASES = [
    Case("bench.summarize.empty", lambda: summarize([]), InputError, "[]"),
    Case("bench.summarize.nan", lambda: summarize([1e-6, float("nan")]), InputError, "nan"),
    Case("bench.summarize.2d", lambda: summarize([[1.0, 2.0]]), InputError, "(1, 2)"),
    Case("bench.speed-ratio.zero", lambda: speed_ratio(summarize([1.0]), summarize([0.0])), InputError, "0.0"),
    Case("bench.plan.unknown-only", lambda: plan(["nosuch.*"]), UnknownOptionError, "nosuch.*"),
]

CLI_CASES = [
    CliCase("cli.bench.unknown-only", ("bench", "--only", "nosuchcase"), "nosuchcase"),
    CliCase("cli.bench.json-under-a-file", ("bench", "--only", "engine.solo12.crba", "--json", f"{UNDER_A_FILE}/r.json"),
            "is a file, not a folder"),
    CliCase("cli.bench.json-is-a-folder", ("bench", "--only", "engine.solo12.crba", "--json", A_FOLDER),
            "is a folder"),
]
CASES = CASES + CLI_CASES
