"""insectmodel.reference reads the thesis's reference file with libyaml's parser where PyYAML has it: the same
values, of the same types, as yaml.safe_load (the pure-Python parser)."""

from importlib import resources

import yaml

from insectmodel import reference


def test_the_reference_file_loads_to_what_yaml_safe_load_gives():
    text = resources.files("insectmodel.data").joinpath(reference.REFERENCE_FILE).read_text()
    # repr: the same keys, values, types (1 vs 1.0) and float digits, in the same order
    assert repr(reference.load_reference()) == repr(yaml.safe_load(text))
