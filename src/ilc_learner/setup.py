from glob import glob

from setuptools import find_packages, setup

package_name = 'ilc_learner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/doc', glob('doc/*.md')),
    ],
    install_requires=['setuptools', 'numpy>=1.26', 'scipy>=1.11', 'rosbags>=0.11'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='LARC AUV team',
    maintainer_email='auv-team@example.org',
    description='Offline ILC learner: rosbag2 in, next feedforward profile out.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'learn = ilc_learner.cli:main',
        ],
    },
)
