"""ConfigError carries the CLI's one-line messages, for ten bad inputs: five
files, two overrides of a file, three dicts (the CLI's --set on an empty file)."""
import os

import pytest

from conftest import EXAMPLES, cli

FILES = {
    "unknown key": "gait:\n  wavelenght: 1\n",
    "out of range": "body:\n  length: -2\n",
    "not a number": "numerics:\n  nodes: many\n",
    "YAML syntax": "gait: [1, 2\n",
    "unknown section": "gate:\n  type: spiral\n",
}
OVERRIDES = {
    "unknown gait": {"gait.type": "turnin"},
    "every below dt": {"output.every": 0.001},
}
DICTS = {
    "zero period": {"gait": {"period": 0}},
    "short vector": {"initial": {"velocity": [1, 2]}},
    "section not a mapping": {"body": "long"},
}


def cli_message(args):
    """The CLI's exit status 2 and its one line on stderr."""
    p = cli("run", *args, "-o", os.devnull + "/nothing", check=False)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1
    return lines[0]


@pytest.mark.parametrize("name", FILES)
def test_file_errors(anguilla, name, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(FILES[name])
    with pytest.raises(anguilla.ConfigError) as e:
        anguilla.load(str(path))
    assert str(e.value) == cli_message([str(path)])
    assert str(e.value).startswith(str(path) + ":")


def test_missing_file(anguilla, tmp_path):
    path = str(tmp_path / "none.yaml")
    with pytest.raises(anguilla.ConfigError) as e:
        anguilla.load(path)
    assert str(e.value) == cli_message([path])


@pytest.mark.parametrize("name", OVERRIDES)
def test_override_errors(anguilla, name):
    import json
    sets = OVERRIDES[name]
    with pytest.raises(anguilla.ConfigError) as e:
        anguilla.load(EXAMPLES[3], set=sets)
    args = [EXAMPLES[3]] + sum((["--set", "%s=%s" % (k, json.dumps(v))]
                                for k, v in sets.items()), [])
    assert str(e.value) == cli_message(args)


@pytest.mark.parametrize("name", DICTS)
def test_dict_errors(anguilla, name, tmp_path):
    import json
    d = DICTS[name]
    with pytest.raises(anguilla.ConfigError) as e:
        anguilla.Config.from_dict(d)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    args = [str(empty)]
    for section, keys in d.items():
        if isinstance(keys, dict):
            args += sum((["--set", "%s.%s=%s" % (section, k, json.dumps(v))]
                         for k, v in keys.items()), [])
        else:
            args += ["--set", "%s=%s" % (section, json.dumps(keys))]
    assert str(e.value) == cli_message(args)
    assert str(e.value).startswith("--set #")


def test_from_dict_equals_the_file(anguilla, tmp_path):
    d = {"gait": {"type": "turning", "wavelength": 0.8, "alpha": [0.1, 0.2, 0.3]},
         "numerics": {"nodes": 21, "t_end": 1.0}, "output": {"snapshots": [1.0]}}
    path = tmp_path / "c.yaml"
    path.write_text("gait:\n  type: turning\n  wavelength: 0.8\n  alpha: [0.1, 0.2, 0.3]\n"
                    "numerics:\n  nodes: 21\n  t_end: 1.0\noutput:\n  snapshots: [1.0]\n")
    assert anguilla.Config.from_dict(d).yaml == anguilla.load(str(path)).yaml
    assert "type: turning" in anguilla.Config.from_dict(d).yaml
