"""No tracked file (and no commit message) names a folder of the machine it was written on.

The forbidden prefixes are made at test time, so this file holds none of them:
the folder that holds this clone (e.g. the developers' work folder), $HOME,
and a fixed list (home folders, the root user's home, the shell jobs' and
pytest's temporary folders). A prefix counts only where a path starts: after
a space, a quote, a bracket, ``=``, ``:`` or ``//`` (``file:///...``), not in
the middle of a relative path.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
SEP = '/'
# Folders that hold many things besides a checkout: forbidding all of them
# would forbid legitimate paths (e.g. a lock folder in the temporary folder).
GENERIC_FOLDERS = {SEP + d for d in ('tmp', 'var' + SEP + 'tmp', 'opt', 'usr', 'srv', 'mnt', 'var')}
START = r'(?<![\w.~-])'   # a path starts here: not inside a word or a relative path


def forbidden_patterns():
    """(regex, what) pairs for absolute paths into this machine's folders."""
    prefixes = {}
    holder = str(REPO_ROOT.parent)
    if holder != SEP and holder not in GENERIC_FOLDERS:
        prefixes[holder + SEP] = 'the folder holding this clone'
    clone = str(REPO_ROOT)
    home = os.environ.get('HOME', '')
    if home not in ('', SEP) and home not in GENERIC_FOLDERS:
        prefixes[home.rstrip(SEP) + SEP] = '$HOME'
    for fixed, folder, what in ((('work',), True, 'the work folder'), (('root',), True, "root's home"),
                                (('tmp', 'bash_jobs'), False, 'shell jobs'),
                                (('tmp', 'pytest-of-'), False, 'pytest tmp')):
        prefixes[SEP + SEP.join(fixed) + (SEP if folder else '')] = what
    patterns = [(re.compile(START + re.escape(p)), f'{p} ({what})') for p, what in prefixes.items()]
    patterns.append((re.compile(START + re.escape(clone) + r'(?![\w.-])'), f'{clone} (this clone)'))
    for home_root in ('home', 'Users'):
        patterns.append((re.compile(START + re.escape(SEP + home_root + SEP) + r'[A-Za-z0-9_.-]+'),
                         f'{SEP}{home_root}{SEP}<user>'))
    return patterns


def offending_lines(text, patterns):
    """[(line number, line, what)] of each line of text that names a forbidden path."""
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for regex, what in patterns:
            if regex.search(line):
                found.append((number, line.strip()[:160], what))
                break
    return found


def git(*args):
    result = subprocess.run(['git', *args], cwd=REPO_ROOT, capture_output=True, timeout=60,
                            stdin=subprocess.DEVNULL)
    if result.returncode != 0:
        pytest.fail(f'git {" ".join(args)} failed: {result.stderr.decode(errors="replace")}',
                    pytrace=False)
    return result.stdout


def test_no_tracked_text_file_names_a_machine_path():
    patterns = forbidden_patterns()
    files = [f for f in git('ls-files', '-z').decode().split('\0') if f]
    assert len(files) > 50, files          # the listing really is the repository
    problems = []
    scanned = 0
    for name in files:
        path = REPO_ROOT / name
        if not path.is_file():             # deleted in the work tree, not yet committed
            continue
        data = path.read_bytes()
        if b'\0' in data[:8192]:
            continue                       # binary (figures, video)
        scanned += 1
        for number, line, what in offending_lines(data.decode('utf-8', errors='replace'), patterns):
            problems.append(f'{name}:{number}: {what}: {line}')
    assert scanned > 50
    assert not problems, 'absolute machine paths in tracked files:\n' + '\n'.join(problems)


def test_no_commit_message_names_a_machine_path():
    log = git('log', '--format=%H %s%n%b%x00').decode(errors='replace')
    patterns = forbidden_patterns()
    problems = []
    for entry in filter(str.strip, log.split('\0')):
        commit = entry.strip().split(' ', 1)[0]
        for number, line, what in offending_lines(entry, patterns):
            problems.append(f'{commit[:10]}: {what}: {line}')
    assert not problems, 'absolute machine paths in commit messages:\n' + '\n'.join(problems)


def test_the_patterns_catch_machine_paths_and_spare_others():
    patterns = forbidden_patterns()
    root = str(REPO_ROOT)
    home_user = SEP.join(('', 'home', 'alice', 'x.py'))
    bad = [f'cd {root}', f'cd {root}{SEP}ros2_ws',
           f'PATH="{SEP}root{SEP}.local{SEP}bin"', f'open({home_user!r})',
           f'file://{SEP}{SEP.join(("work", "x"))}',
           f'log in {SEP}tmp{SEP}bash_jobs.0{SEP}j1{SEP}stdout']
    if str(REPO_ROOT.parent) not in GENERIC_FOLDERS | {SEP}:   # a clone in the temporary folder: not forbidden
        bad.append(f'see `{REPO_ROOT.parent}{SEP}shared{SEP}docs{SEP}a.md`')
    good = ['cd ros2_ws/src/lls_sim', f'lock folder {SEP}tmp{SEP}lls_ros_domain_ids',
            'ros2_ws/install/setup.bash', SEP.join(('docs', 'work', 'notes.md')),   # relative, a 'work' folder
            f'{SEP}dev{SEP}ttyUSB0', 'the homework/ folder']
    for line in bad:
        assert offending_lines(line, patterns), line
    for line in good:
        assert not offending_lines(line, patterns), line
