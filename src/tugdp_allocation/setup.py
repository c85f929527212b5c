
from setuptools import find_packages, setup

PACKAGE = 'tugdp_allocation'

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
    description='Tug geometry and constrained thrust allocation (OSQP) for four pushing-only tugs.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'allocator = tugdp_allocation.allocator_node:main',
            'consequence = tugdp_allocation.consequence_node:main',
        ],
    },
)
