"""`pathfollow generate`: write one world of a generated level family as a scenario file."""

from __future__ import annotations

import argparse

from pathfollow.cli.common import EXIT_OK, check_writable_file
from pathfollow.io.atomic import atomic_write_text


def cmd_generate(args: argparse.Namespace) -> int:
    from pathfollow.experiments.families import check_family, generate
    from pathfollow.model.toml_text import to_toml

    check_family(args.family, args.difficulty, names=("family", "--difficulty"))
    check_writable_file(args.output, "-o")
    made = generate(args.family, args.seed, args.difficulty)
    header = (
        f"pathfollow generate {args.family} --seed {args.seed} --difficulty {args.difficulty}"
        f" ({made.tries} draws refused before this one)"
    )
    atomic_write_text(args.output, to_toml(made.raw, header=header))
    s = made.scenario
    print(f"{args.output}: {s.name}, {len(s.walls)} walls, {len(s.obstacles)} moving obstacles")
    return EXIT_OK
