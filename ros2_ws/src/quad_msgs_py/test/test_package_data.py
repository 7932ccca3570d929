"""quad_msgs_py.package_data: a package's data files from its source tree, else from the ament index."""

from pathlib import Path

import pytest

from quad_msgs_py.package_data import PackageDataError, package_share

SOURCE = Path(__file__).resolve().parents[1]  # ros2_ws/src/quad_msgs_py, beside its package.xml


def test_the_source_tree_is_taken_where_its_package_xml_names_the_package(monkeypatch):
    monkeypatch.setenv("AMENT_PREFIX_PATH", "/nonexistent")
    assert package_share("quad_msgs_py", SOURCE) == SOURCE
    with pytest.raises(PackageDataError, match="does not list quad_sim"):  # another package's manifest is not its tree
        package_share("quad_sim", SOURCE)


def test_an_install_space_is_found_through_the_ament_index(monkeypatch, tmp_path):
    prefix = tmp_path / "install" / "quad_demo"
    (prefix / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (prefix / "share" / "ament_index" / "resource_index" / "packages" / "quad_demo").touch()
    (prefix / "share" / "quad_demo" / "gains").mkdir(parents=True)
    site = tmp_path / "install" / "lib" / "site-packages"  # where an installed module lives: no package.xml
    site.mkdir(parents=True)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert package_share("quad_demo", site) == prefix / "share" / "quad_demo"


def test_neither_names_both_places_looked_at(monkeypatch, tmp_path):
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    with pytest.raises(PackageDataError, match=r"quad_demo: no data files: .* is not its source directory .*AMENT_PREFIX_PATH=<unset>"):
        package_share("quad_demo", tmp_path)
    prefix = tmp_path / "prefix"
    (prefix / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (prefix / "share" / "ament_index" / "resource_index" / "packages" / "quad_demo").touch()
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    with pytest.raises(PackageDataError, match=r"names .*share/quad_demo, which does not exist"):
        package_share("quad_demo", tmp_path)
    assert issubclass(PackageDataError, FileNotFoundError)
