/* partial: three lit triangles; the second and third follow a glColor3ubv, a call litmus does not model, so only
 * the first is judged: 1 of 3 lit draws, the cause counted once for the two draws it keeps unjudged. */
#include <GL/freeglut.h>

static void triangle(float x)
{
    glBegin(GL_TRIANGLES);
    glNormal3f(0.0f, 0.0f, 1.0f);
    glVertex3f(x, 0.0f, 0.0f);
    glVertex3f(x + 0.3f, 0.0f, 0.0f);
    glVertex3f(x, 0.3f, 0.0f);
    glEnd();
}

int main(int argc, char **argv)
{
    static const GLubyte red[3] = {255, 0, 0};
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("partial");
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glClear(GL_COLOR_BUFFER_BIT);
    triangle(-0.9f);
    glColor3ubv(red);
    triangle(-0.4f);
    triangle(0.1f);
    glutSwapBuffers();
    return 0;
}
