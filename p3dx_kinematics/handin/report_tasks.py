"""
The workshop's points as the assignment states them (Spanish, as written) with a summary.

Source: the workshop hand-in "Robótica - Taller 2 Cinemática de Robots móviles" (Universidad
de los Andes, 2019), the seed of this project. Words in brackets close a sentence the
source breaks off. The report quotes the point of each scenario it covers, as written in
any language; the title and summary are messages of the catalogue (``language``).
"""

from dataclasses import dataclass

from p3dx_kinematics.handin.language import N_


@dataclass(frozen=True)
class Task:
    """One point of the workshop: number, title and summary (msgids), original wording."""

    point: int
    title: str
    original: str
    summary: str


TASKS = {
    'pose_calculator': Task(
        1, N_('Pose after consecutive constant-velocity motions'),
        'Un robot móvil se encuentra estático en el punto inicial ξ_I0 = [1, −2, −π]ᵀ y se '
        'dispone a realizar tres movimientos consecutivos de la siguiente manera: primero se '
        'empieza a mover con una velocidad constante de ξ̇_R = [−0.5, 1.5, π/4]ᵀ por 1.5 '
        'segundos, luego se mueve con una velocidad constante de ξ̇_R = [0, 2, −π/4]ᵀ por 2 '
        'segundos. Finalmente, se mueve con velocidad constante de ξ̇_I = [2, 2, 0]ᵀ durante '
        '3 segundos. Determine la posición y dirección final del robot en el marco global de '
        'referencia pasados los 6.5 segundos. Muestre el procedimiento (ecuaciones y '
        'resultados parciales) paso a paso.',
        N_('From ξ_I0 = [1, −2, −π], move 1.5 s at ξ̇_R = [−0.5, 1.5, π/4], 2 s at '
           'ξ̇_R = [0, 2, −π/4], 3 s at ξ̇_I = [2, 2, 0]; give the final pose in frame I after '
           '6.5 s, step by step.')),
    'teleop': Task(
        2, N_('Keyboard teleoperation with a speed setting'),
        'Cree un nodo en ROS que permita a un usuario controlar el robot Pioneer_p3dx en '
        'V-Rep. La interfaz de control (teclado, control, hardware, etc) es de libre decisión '
        'de cada grupo y debe ser descrita en el documento de entrega. Se espera que el '
        'control sea lo más natural posible (i.e., que sea fácil e intuitivo de controlar). '
        'Además, el usuario debe poder controlar la velocidad general con la que se mueve el '
        'robot. El ingreso de esta velocidad se realizará como argumento cuando se lanza el '
        'nodo; en ningún caso se admitirá tener que modificar el código para actualizar la '
        'velocidad. A medida que el robot se mueve, el programa deberá mostrar una pantalla '
        'donde se represente su posición en el plano global de referencia en tiempo real y se '
        'aprecie el camino recorrido por el mismo desde que se inició la simulación. Esta '
        'gráfica debe ser almacenada en un archivo .png en una carpeta results dentro del '
        'paquete creado al finalizar la simulación de V-Rep. Realice y entregue un vídeo '
        'mostrando cómo se hace el control del robot.',
        N_('Drive the P3-DX from the keyboard, the overall speed given at launch (and, as a '
           'bonus, changed in a GUI); plot the pose in frame I live and save the path as PNG.')),
    'profile': Task(
        3, N_('Following a wheel-speed profile read from a file'),
        'Cree un nodo en ROS que lea de un archivo de texto un perfil de velocidad para el '
        'robot Pioneer_p3dx de V-Rep y simule su movimiento en el marco de referencia global. '
        'El nombre del archivo se debe pasar como argumento cuando se lanza el nodo. Su '
        'programa debe generar una gráfica en el marco global de referencia que vaya '
        'mostrando la posición actual del robot (exacta) en tiempo real y el camino recorrido. '
        'En la misma gráfica se debe mostrar la posición y camino recorrido del robot simulado '
        'en V-Rep. Al mismo tiempo, el programa debe controlar el robot en V-Rep de manera que '
        'éste se mueva de acuerdo a los perfiles de velocidad dados. Al finalizar el '
        'movimiento del robot, se debe desplegar una ventana en la que se observe el error de '
        'posición del robot en V-Rep en el eje vertical y el tiempo de simulación en el eje '
        'horizontal. El cálculo de la cinemática del robot debe ser implementado por cada '
        'grupo; no se admite usar programas realizados por otros. Tanto la gráfica generada '
        'del error como la de la trayectoria realizada por el robot deben ser almacenadas en '
        'archivos .png en una carpeta results dentro del paquete al finalizar [la '
        'simulación].',
        N_('Read a wheel-speed profile (right, left [rad/s], duration [s] per line), drive the '
           'simulated robot with it, compute the exact pose alongside, plot both paths and the '
           'position error over simulation time, and save the figures.')),
    'go_to_pose': Task(
        4, N_('Driving to a goal pose with a polar control law'),
        'Cree un nodo en ROS que reciba como parámetro de entrada (al lanzar el nodo) 3 '
        'números que corresponderán a la posición final del robot ξ_If = [x_f, y_f, θ_f]ᵀ e '
        'implemente la cinemática y ley de control necesarios para llevar al robot desde la '
        'posición inicial hasta la posición final. Asegúrese que el robot en V-Rep inicia la '
        'simulación estando en la posición inicial ξ_I0 = [0, 0, −π]ᵀ. Programe su nodo para '
        'que si el usuario no ingresa parámetros, se asuma que la posición final es '
        'ξ_If = [40, 40, π/2]ᵀ. Al ejecutar el nodo se deberá mostrar en tiempo real una '
        'gráfica en el marco global de referencia con la posición actual del robot (exacta) y '
        'la posición del robot en el simulador en tiempo real y el camino recorrido en los '
        'dos casos. Al finalizar el movimiento del robot, se debe desplegar una ventana en la '
        'que se observe el error de posición del robot en V-Rep en el eje vertical y el '
        'tiempo de simulación en el eje horizontal. [...] El tiempo de simulación debe ser '
        'leído de V-Rep. En el informe escrito incluya las ecuaciones de la cinemática y '
        'control usadas en el programa junto con el valor de los parámetros. Especifique cómo '
        'se escogieron los valores de k_ρ, k_α y k_β. Realice y entregue un vídeo mostrando '
        'cómo se mueve el robot en la simulación.',
        N_('Drive from ξ_I0 = [0, 0, −π] to a goal pose given at launch (default [40, 40, π/2]) '
           'with a kinematic control law; plot the exact and simulated paths and the position '
           'error; give the equations, the parameter values and how k_ρ, k_α, k_β were chosen.')),
}
