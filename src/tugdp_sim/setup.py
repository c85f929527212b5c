from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'tugdp_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/scenarios', sorted(glob('scenarios/*.yaml'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    tests_require=['pytest'],
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='Ship-plus-disturbance plant, GNSS/gyro sensors, scenarios and the in-process closed loop of tugdp.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant = tugdp_sim.plant_node:main',
            'sensors = tugdp_sim.sensors_node:main',
            'drivers = tugdp_sim.drivers_node:main',
            'recorder = tugdp_sim.recorder_node:main',
            'composed = tugdp_sim.composed:main',
        ],
    },
)
