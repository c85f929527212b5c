
from setuptools import find_packages, setup

PACKAGE = 'tugdp_observer'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    tests_require=['pytest'],
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='Fossen and Strand passive nonlinear observer (wave filter, bias and velocity estimation) for tugdp.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'observer = tugdp_observer.observer_node:main',
            'navsat = tugdp_observer.navsat_node:main',
        ],
    },
)
