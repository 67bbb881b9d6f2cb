"""The command line: help everywhere; unfilled commands say so and exit 2."""

import json

from click.testing import CliRunner

from obman_gen.cli import main


def commands(group, prefix=()):
    for name, cmd in group.commands.items():
        yield prefix + (name,)
        if hasattr(cmd, "commands"):
            yield from commands(cmd, prefix + (name,))


def test_help_on_every_command():
    runner = CliRunner()
    for path in [()] + list(commands(main)):
        res = runner.invoke(main, list(path) + ["--help"])
        assert res.exit_code == 0, (path, res.output)
        assert "Usage:" in res.output


def test_recipe_show_and_keys():
    runner = CliRunner()
    res = runner.invoke(main, ["recipe", "show", "smoke", "--json", "--set", "image.width=64"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["image"]["width"] == 64
    res = runner.invoke(main, ["recipe", "keys"])
    assert res.exit_code == 0 and "camera.z_max" in res.output
