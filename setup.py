"""Builds fibertwin's Python module with the project's own CMake (Debian 12 has setuptools but no
scikit-build). FIBERTWIN_BUILD_DIR names a configured build tree to reuse (the release preset's
build/ is one); otherwise a private one is configured under setuptools' build directory."""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
# setup.cfg puts setuptools' files here; egg_info needs the folder to exist.
os.makedirs(os.path.join(ROOT, "build", "setuptools"), exist_ok=True)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.environ.get("FIBERTWIN_BUILD_DIR")
        if not build_dir:
            build_dir = os.path.join(os.path.abspath(self.build_temp), "cmake")
            subprocess.check_call([
                "cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja",
                "-DCMAKE_BUILD_TYPE=Release", "-DFIBERTWIN_PYTHON=ON",
                "-DFIBERTWIN_BUILD_TESTS=OFF", "-DFIBERTWIN_BUILD_BENCH=OFF",
                "-DPython3_EXECUTABLE=" + sys.executable,
            ])
        subprocess.check_call(["cmake", "--build", build_dir, "--target", "fibertwin_python"])
        built = os.path.join(build_dir, "python", "fibertwin")
        module = [f for f in os.listdir(built) if f.startswith("_core.") and f.endswith(".so")]
        if len(module) != 1:
            raise RuntimeError(f"expected one _core module in {built}, found {module}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(built, module[0]), target)


setup(
    packages=["fibertwin"],
    package_dir={"fibertwin": "tools/python/fibertwin"},
    ext_modules=[Extension("fibertwin._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
)
