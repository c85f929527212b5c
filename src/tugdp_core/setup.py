from setuptools import find_packages, setup

PACKAGE = 'tugdp_core'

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
    description='The pure numerical core of tugdp (no rclpy).',
    license='Apache-2.0',
)
