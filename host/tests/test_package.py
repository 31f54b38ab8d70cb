import fixel


def test_version_is_set() -> None:
    assert fixel.__version__.count(".") == 2
