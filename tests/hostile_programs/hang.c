/* hang: draws and shows one frame, then loops forever without returning to freeglut. litmus trace must stop it
 * (and its Xvfb) at --trace-timeout and say so in one line (exit 2). */
#include <GL/freeglut.h>

static void display(void)
{
    glClear(GL_COLOR_BUFFER_BIT);
    glBegin(GL_TRIANGLES);
    glVertex3f(-0.5f, -0.5f, 0.0f);
    glVertex3f(0.5f, -0.5f, 0.0f);
    glVertex3f(0.0f, 0.5f, 0.0f);
    glEnd();
    glutSwapBuffers();
    for (volatile unsigned long spin = 0;; ++spin) {
    }
}

int main(int argc, char **argv)
{
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("hang");
    glutDisplayFunc(display);
    glutMainLoop();
    return 0;
}
