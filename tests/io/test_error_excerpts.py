"""A message quotes at most EXCERPT characters of a bad value, and what is wrong with it
after, whole: a refusal of a file deep in a tree still says why."""

from gfimu_design.errors import EXCERPT, InputError
from gfimu_design.io.output_paths import NOT_OURS, check_table_file


def test_a_short_value_is_quoted_whole():
    assert str(InputError("lever_arm", "a length", "5 kg")) == \
        "lever_arm: expected a length, got '5 kg'"


def test_a_deep_path_keeps_the_reason_it_was_refused(tmp_path):
    deep = tmp_path.joinpath(*["a_long_folder_name"] * 12)
    deep.mkdir(parents=True)
    theirs = deep / "theirs.csv"
    theirs.write_text("their,own\n1,2\n")
    try:
        check_table_file(theirs, "status,path,reason,")
    except InputError as err:
        message, again = str(err), str(err.at("--out"))
    got = message.split(", got ", 1)[1]
    assert got.startswith(repr(str(theirs))[:EXCERPT - 1] + "…")
    assert got.endswith(f" ({NOT_OURS})") and again.endswith(f" ({NOT_OURS})")
    assert theirs.read_text() == "their,own\n1,2\n"
