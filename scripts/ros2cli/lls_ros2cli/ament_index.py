"""The ament resource index, read exactly as ament_index_python does.

A package ``pkg`` is installed in the first prefix of AMENT_PREFIX_PATH
holding ``share/ament_index/resource_index/packages/pkg``. Pure stdlib, so
that ``ros2 run`` does not import ROS Python packages at all.
"""
import os

RESOURCE_INDEX = os.path.join('share', 'ament_index', 'resource_index')


def prefixes(environ=None):
    """The AMENT_PREFIX_PATH entries, in search order (empty entries dropped)."""
    environ = os.environ if environ is None else environ
    return [p for p in environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def package_prefix(package_name, environ=None):
    """The install prefix of ``package_name``, or None when it is not in the index."""
    if not package_name or '/' in package_name:
        return None
    for prefix in prefixes(environ):
        marker = os.path.join(prefix, RESOURCE_INDEX, 'packages', package_name)
        if os.path.isfile(marker):
            return prefix
    return None


def package_share_directory(package_name, environ=None):
    """``<prefix>/share/<package_name>``, or None when the package is unknown."""
    prefix = package_prefix(package_name, environ)
    return None if prefix is None else os.path.join(prefix, 'share', package_name)


def resource_names(resource_type, environ=None):
    """Names registered under ``resource_type`` in any prefix (sorted, unique)."""
    names = set()
    for prefix in prefixes(environ):
        directory = os.path.join(prefix, RESOURCE_INDEX, resource_type)
        if os.path.isdir(directory):
            names.update(n for n in os.listdir(directory) if not n.startswith('.'))
    return sorted(names)


def read_resource(resource_type, name, environ=None):
    """Content of the first ``resource_type/name`` marker, or None."""
    for prefix in prefixes(environ):
        path = os.path.join(prefix, RESOURCE_INDEX, resource_type, name)
        if os.path.isfile(path):
            with open(path, encoding='utf-8') as handle:
                return handle.read()
    return None
