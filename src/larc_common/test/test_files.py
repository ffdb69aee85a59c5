"""Atomic writes."""

from pathlib import Path

from larc_common.files import (
    check_output_directory,
    OutputExistsError,
    OutputPathError,
    write_atomically,
)
import pytest


def test_writes_then_refuses_to_overwrite_unless_asked(tmp_path: Path) -> None:
    target = tmp_path / 'out.txt'
    write_atomically(target, lambda p: p.write_text('one'))
    assert target.read_text() == 'one'
    with pytest.raises(OutputExistsError, match='--force'):
        write_atomically(target, lambda p: p.write_text('two'))
    assert target.read_text() == 'one'
    write_atomically(target, lambda p: p.write_text('two'), overwrite=True)
    assert target.read_text() == 'two'
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not mkstemp's private mode


def test_failed_write_leaves_nothing_behind(tmp_path: Path) -> None:
    target = tmp_path / 'out.txt'
    target.write_text('old')

    def broken(path: Path) -> None:
        path.write_text('half')
        raise RuntimeError('disk full')

    with pytest.raises(RuntimeError, match='disk full'):
        write_atomically(target, broken, overwrite=True)
    assert target.read_text() == 'old'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['out.txt']


def test_refuses_a_missing_folder_and_a_directory_before_writing(tmp_path: Path) -> None:
    called = []
    with pytest.raises(OutputPathError, match=r'does not exist.*create the folder'):
        write_atomically(tmp_path / 'no' / 'out.txt', called.append)
    (tmp_path / 'folder').mkdir()
    with pytest.raises(OutputPathError, match='is a directory; --force replaces files only'):
        write_atomically(tmp_path / 'folder', called.append, overwrite=True)
    assert called == [] and sorted(p.name for p in tmp_path.iterdir()) == ['folder']


def test_a_directory_output_is_never_created_through_or_over_a_file(tmp_path: Path) -> None:
    (tmp_path / 'file').write_text('keep')
    with pytest.raises(OutputPathError, match='is a file; --force replaces directories only'):
        check_output_directory(tmp_path / 'file', overwrite=True)
    with pytest.raises(OutputPathError, match=r'is a file, so .* cannot be created'):
        check_output_directory(tmp_path / 'file' / 'bag')
    (tmp_path / 'bag').mkdir()
    with pytest.raises(OutputExistsError, match='--force'):
        check_output_directory(tmp_path / 'bag')
    check_output_directory(tmp_path / 'bag', overwrite=True)
    check_output_directory(tmp_path / 'runs' / 'k0')  # missing parents are the writer's job
