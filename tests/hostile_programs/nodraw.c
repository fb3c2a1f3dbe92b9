/* nodraw: two frames that are cleared and shown, with no draw in either: nothing to judge, which litmus trace
 * must never call a pass (exit 1, said in one line). */
#include <GL/freeglut.h>

int main(int argc, char **argv)
{
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("nodraw");
    glEnable(GL_LIGHTING);
    for (int frame = 0; frame < 2; ++frame) {
        glClear(GL_COLOR_BUFFER_BIT);
        glutSwapBuffers();
    }
    return 0;
}
