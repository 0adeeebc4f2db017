"""Import paths the README documented before 0.2 still resolve, with a DeprecationWarning."""

import pytest


@pytest.mark.parametrize(("old_module", "name", "new_module"), [
    ("bem_sheet.vawt", "load_vawt_case", "bem_sheet.inputs.vawt_case"),
    ("bem_sheet.vawt", "load_dmst_case", "bem_sheet.inputs.vawt_case"),
    ("bem_sheet.hawt.optimize", "write_case", "bem_sheet.inputs.case_writer"),
    ("bem_sheet.hawt.optimize", "case_toml", "bem_sheet.inputs.case_writer"),
])
def test_a_moved_name_warns_and_is_the_new_object(old_module, name, new_module):
    import importlib

    old = importlib.import_module(old_module)
    new = getattr(importlib.import_module(new_module), name)
    with pytest.warns(DeprecationWarning, match=f"{new_module}.{name}"):
        assert getattr(old, name) is new


def test_an_unknown_name_is_still_an_attribute_error():
    import bem_sheet.vawt

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        bem_sheet.vawt.nope  # noqa: B018
